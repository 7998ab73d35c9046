string<=63 subject
string<=63 relation
string<=63 object        # = subject for attributes
