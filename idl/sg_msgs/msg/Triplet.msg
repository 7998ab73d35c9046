# One fact of the scene graph, (subject, relation, object).
string<=63 subject
string<=63 relation
# = subject for attributes
string<=63 object
