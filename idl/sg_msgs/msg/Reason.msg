# Why one atom of a failed check is as it is, in the numbers of the plugin
# that decides it: "gap 12.4 mm > 5 mm (create); overlap 64 % ≥ 20 %
# (create)"; or why it cannot be ("the cell's tables do not admit on_top_of
# for a cone and a cube"). The atom is one of the reply's missing (must_hold)
# or present ones.
string atom
bool must_hold
string why
