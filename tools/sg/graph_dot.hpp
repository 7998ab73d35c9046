// The scene graph as Graphviz draws it: the DOT text (one node per object,
// its id on top and its attributes listed below, one labelled arrow per
// relation, subject -> object), and Graphviz's `dot` program run on it.
// sg dot writes the pictures to files; sg web serves them.
#pragma once

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "sg/expected.hpp"
#include "sg/io/graph_format.hpp"

namespace sg::tools {

struct DotStyle {
  // Drawn highlighted: these objects' boxes, these relations' arrows (what
  // changed last).
  std::set<std::string> changed_objects;
  std::set<io::NamedTriplet> changed_triplets;
  // Objects joined by this relation (either way, transitively) are drawn
  // in one box: a stack. Empty: none.
  std::string stack_relation;
};

// The graph as DOT, objects in order of first appearance in `triplets`,
// under the label `title`. Names may hold any bytes: they are escaped to
// printable UTF-8 (Graphviz refuses invalid UTF-8), then quoted.
std::string to_dot(const std::string& title, const std::vector<io::NamedTriplet>& triplets, const DotStyle& style = {});

struct ProgramRun {
  int spawn_error = 0;  // errno of the spawn (ENOENT: not installed), 0 if it ran
  int exit_code = -1;
  std::string out, err;
};

// Runs a program (found on PATH) without a shell: `input` on its stdin (else
// /dev/null), its stdout collected when `capture_out` (else /dev/null), its
// stderr collected.
ProgramRun run_program(const std::vector<std::string>& args, const std::string* input = nullptr,
                       bool capture_out = false);

// The SVG Graphviz's `dot` draws of `dot_text`, or why not.
Expected<std::string> svg_of(const std::string& dot_text);

}  // namespace sg::tools
