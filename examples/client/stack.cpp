// A cobot program's loop over sg::client (docs/CLIENT.md): the thesis cell's
// test 1, stacking. For each operation it waits until the action's pre
// condition holds in the live cell, then until its post condition holds,
// and prints both; at a timeout, why the condition does not hold.
//   stack CELL [DDS_CONFIG]     (against sgd --cell CELL, the same DDS config)

#include <chrono>
#include <iostream>
#include <string>
#include <vector>

#include <sg/client.hpp>

struct Operation {
  std::string action;
  std::vector<std::string> args;  // the gripper left out: a free variable
};

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: stack CELL [DDS_CONFIG]\n";
    return 2;
  }
  try {
    sg::Client client(argv[1], argc > 2 ? std::optional<std::filesystem::path>(argv[2]) : std::nullopt);
    if (!client.wait_for_service(std::chrono::seconds(10))) {
      std::cerr << "no sgd serves cell " << argv[1] << '\n';
      return 1;
    }
    const std::vector<Operation> operations = {
        {"pick", {"cube_1"}}, {"stack", {"cube_1", "cube_2"}}, {"pick", {"cone_1"}}, {"stack", {"cone_1", "cube_1"}}};
    // Each wait goes on from the event the last one ended at: it misses no
    // event after it. The first, from the event the cell is at now.
    std::uint64_t event = client.check_action("pick", {"cube_1"}, false).event_number;
    std::cout << "cell " << argv[1] << " at event " << event << std::endl;
    for (const Operation& op : operations) {
      std::string call = op.action + "(";
      for (const std::string& a : op.args) call += (call.back() == '(' ? "" : ", ") + a;
      call += ")";
      for (const bool post : {false, true}) {
        const sg::Answer a = client.wait_for_action(op.action, op.args, post, std::chrono::seconds(30), event);
        const char* side = post ? "post" : "pre";
        if (!a.understood) {
          std::cerr << call << ": " << a.error << '\n';
          return 2;
        }
        if (!a.holds) {
          std::cout << call << ": " << side << " did not hold within 30 s; at event " << a.event_number << ": "
                    << a.explanation << '\n';
          return 1;
        }
        std::cout << call << ": " << side << " holds at event " << a.event_number << std::endl;
        event = a.event_number;
      }
    }
    // A condition of the language, waited for with a watch of sgd's.
    const sg::Answer tower = client.wait_for("on_top_of(cone_1, cube_1), on_top_of(cube_1, cube_2)",
                                             std::chrono::seconds(5));
    std::cout << "tower: " << (tower.holds ? "built" : "not built") << " at event " << tower.event_number << '\n';
    return tower.holds ? 0 : 1;
  } catch (const sg::ClientError& e) {
    std::cerr << "stack: " << e.what() << '\n';
    return 1;
  }
}
