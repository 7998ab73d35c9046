// `sg plugin-check`: runs sg-plugin-check from the directory of this sg.
// plugin-check is its own executable because it links the allocation probe,
// which replaces the allocator of the whole executable (tools/sg/plugin_check.cpp).

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <system_error>
#include <vector>

#include "sg/io/cli.hpp"

namespace sg::tools {

int plugin_check_main(int argc, char** argv) {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) {
    std::cerr << "sg plugin-check: cannot find this executable: " << ec.message() << "\n";
    return cli::kExitFailure;
  }
  const std::filesystem::path helper = exe.parent_path() / "sg-plugin-check";
  std::string name = helper.string();
  std::vector<char*> args;
  args.push_back(name.data());
  for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  execv(helper.c_str(), args.data());  // an absolute path: no PATH search
  std::cerr << "sg plugin-check: cannot run " << helper.string() << ": " << std::generic_category().message(errno)
            << "\n";
  return cli::kExitFailure;
}

}  // namespace sg::tools
