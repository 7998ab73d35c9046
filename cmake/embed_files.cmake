# Writes a C++ source that holds files as byte arrays, for an executable
# that serves them (sg web's page). Run as a script:
#   cmake -DOUT=web_assets.cpp -DNAMESPACE=sg::tools -DFILES="a.html;b.js" -P embed_files.cmake
# The source defines `const EmbeddedFile kEmbeddedFiles[]` (name = the
# file's name without its directory, data, size) and kEmbeddedFileCount.
set(text "// Written by cmake/embed_files.cmake from ${FILES}; do not edit.\n#include <cstddef>\n\nnamespace ${NAMESPACE} {\n\n")
string(APPEND text "struct EmbeddedFile {\n  const char* name;\n  const unsigned char* data;\n  std::size_t size;\n};\n\n")
set(index 0)
set(table "")
foreach(file IN LISTS FILES)
  file(READ "${file}" hex HEX)
  string(LENGTH "${hex}" hex_length)
  math(EXPR size "${hex_length} / 2")
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
  string(REGEX REPLACE "((0x[0-9a-f][0-9a-f],){24})" "\\1\n  " bytes "${bytes}")
  get_filename_component(name "${file}" NAME)
  string(APPEND text "static const unsigned char kFile${index}[] = {\n  ${bytes}0x00};\n\n")
  string(APPEND table "    {\"${name}\", kFile${index}, ${size}},\n")
  math(EXPR index "${index} + 1")
endforeach()
string(APPEND text "extern const EmbeddedFile kEmbeddedFiles[] = {\n${table}};\nextern const std::size_t kEmbeddedFileCount = ${index};\n\n}  // namespace ${NAMESPACE}\n")
file(WRITE "${OUT}.tmp" "${text}")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")
