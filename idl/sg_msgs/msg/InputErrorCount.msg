# Refused input of one kind, counted since sgd started (Status.input_errors_by_reason).
string<=63 reason
uint64 count
