# One assignment of a condition's free variables that satisfies it: the
# objects' ids, in the order of the reply's variables.
string<=63[<=64] values
