#!/usr/bin/env python3
"""A cobot program's loop over `import sg` (docs/CLIENT.md): the thesis
cell's test 1, stacking. For each operation it waits until the action's pre
condition holds in the live cell, then until its post condition holds, and
prints both; at a timeout, why the condition does not hold.

    stack.py CELL [DDS_CONFIG]     (against sgd --cell CELL, the same DDS config)
"""
import sys

import sg

OPERATIONS = [  # the gripper left out: a free variable
    ("pick", ["cube_1"]),
    ("stack", ["cube_1", "cube_2"]),
    ("pick", ["cone_1"]),
    ("stack", ["cone_1", "cube_1"]),
]


def main(cell, dds_config=None):
    client = sg.Client(cell, dds_config)
    if not client.wait_for_service(10):
        print(f"no sgd serves cell {cell}", file=sys.stderr)
        return 1
    # Each wait goes on from the event the last one ended at: it misses no
    # event after it. The first, from the event the cell is at now.
    event = client.check_action("pick", ["cube_1"]).event_number
    print(f"cell {cell} at event {event}", flush=True)
    for action, args in OPERATIONS:
        call = f"{action}({', '.join(args)})"
        for post in (False, True):
            side = "post" if post else "pre"
            a = client.wait_for_action(action, args, post, timeout=30, from_event=event)
            if not a.understood:
                print(f"{call}: {a.error}", file=sys.stderr)
                return 2
            if not a.holds:
                print(f"{call}: {side} did not hold within 30 s; at event {a.event_number}: {a.explanation}")
                return 1
            print(f"{call}: {side} holds at event {a.event_number}", flush=True)
            event = a.event_number
    # A condition of the language, waited for with a watch of sgd's.
    tower = client.wait_for("on_top_of(cone_1, cube_1), on_top_of(cube_1, cube_2)", timeout=5)
    print(f"tower: {'built' if tower.holds else 'not built'} at event {tower.event_number}")
    return 0 if tower.holds else 1


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit("usage: stack.py CELL [DDS_CONFIG]")
    sys.exit(main(*sys.argv[1:3]))
