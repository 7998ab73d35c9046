#!/usr/bin/env python3
"""import sg (docs/CLIENT.md "Python") against sgd on the thesis cell:
examples/client/stack.py's loop, a bad condition, a wait that times out,
on_change's flips through poll(). Run by ctest (client_python) with
PYTHONPATH at the built module, SG_BIN_DIR and SG_SOURCE_DIR."""
import os
import re
import subprocess
import sys
import time
import unittest

import sg

BIN = os.environ["SG_BIN_DIR"]
SOURCE = os.environ["SG_SOURCE_DIR"]
DDS = os.path.join(SOURCE, "config", "dds", "loopback.xml")
SCENE = os.path.join(SOURCE, "config", "scenarios", "thesis_test1_stacking.toml")


def cell_for(test):
    return f"cp_{test}_{os.getpid()}"


def start_sgd(cell):
    return subprocess.Popen([os.path.join(BIN, "sgd"), "--cell", cell, "--dds-config", DDS],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def publish(cell):
    return subprocess.Popen([os.path.join(BIN, "sg-sim"), "--scenario", SCENE, "--publish", "--cell", cell,
                             "--speed", "10", "--dds-config", DDS], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


class ClientTest(unittest.TestCase):
    def setUp(self):
        self.procs = []

    def tearDown(self):
        for p in self.procs:
            if p.poll() is None:
                p.kill()
            p.wait()

    def sgd(self, cell):
        self.procs.append(start_sgd(cell))

    def test_the_stacking_example_sees_each_pre_hold_before_its_post(self):
        cell = cell_for("example")
        self.sgd(cell)
        example = subprocess.Popen([sys.executable, os.path.join(SOURCE, "examples", "client", "stack.py"), cell, DDS],
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.procs.append(example)
        first = example.stdout.readline()  # connected, at the event it starts from
        self.assertIn(" at event ", first, example.stderr.read() if not first else first)
        source = publish(cell)
        self.procs.append(source)
        self.assertEqual(source.wait(30), 0)
        out, err = example.communicate(timeout=30)
        self.assertEqual(example.returncode, 0, out + err)
        seen = re.findall(r"(\w+\([^)]*\)): (pre|post) holds at event (\d+)", out)
        ops = ["pick(cube_1)", "stack(cube_1, cube_2)", "pick(cone_1)", "stack(cone_1, cube_1)"]
        self.assertEqual([(op, side) for op, side, _ in seen], [(op, side) for op in ops for side in ("pre", "post")])
        events = [int(e) for _, _, e in seen]
        for i in range(0, len(events), 2):
            self.assertLess(events[i], events[i + 1], out)  # the pre held before the post
            if i > 0:
                self.assertLessEqual(events[i - 1], events[i], out)
        self.assertIn("tower: built", out)

    def test_a_bad_condition_a_timeout_and_on_change(self):
        cell = cell_for("api")
        self.sgd(cell)
        client = sg.Client(cell, DDS)
        self.assertTrue(client.wait_for_service(15))
        a = client.check("on_top_of(cube_1 cube_2)")
        self.assertFalse(a.understood)
        self.assertFalse(a)
        self.assertIn(":18: expected ',' or ')'", a.error)
        self.assertIn("\n  on_top_of(cube_1 cube_2)\n                   ^", a.error)

        start = time.monotonic()
        a = client.wait_for("on_top_of(cube_2, cone_1)", timeout=0.5)
        self.assertGreaterEqual(time.monotonic() - start, 0.5)
        self.assertTrue(a.understood, a.error)
        self.assertFalse(a.holds)
        self.assertEqual(a.missing, ["on_top_of(cube_2, cone_1)"])
        self.assertIn("missing: on_top_of(cube_2, cone_1)", a.explanation)

        with self.assertRaisesRegex(sg.ClientError, "on_top_of relates two objects"):
            client.on_change("bad", "on_top_of(cone_1)", lambda holds, event: None)
        flips = []
        self.assertFalse(client.on_change("held", "exists ?x (held(?x))", lambda h, e: flips.append((h, e))))
        source = publish(cell)
        self.procs.append(source)
        a = client.wait_for_action("stack", ["cone_1", "cube_1"], post=True, timeout=20, from_event=0)
        self.assertTrue(a.holds, a.explanation)
        self.assertEqual(source.wait(20), 0)
        a = client.check("on_top_of(cube_1, cone_1)")  # failed at the newest event: with its reason
        self.assertEqual([(r.atom, r.must_hold, r.why) for r in a.reasons],
                         [("on_top_of(cube_1, cone_1)", True,
                           "the cell's tables do not admit on_top_of for a cube and a cone")])
        deadline = time.monotonic() + 10
        while len(flips) < 4 and time.monotonic() < deadline:
            client.poll(0.1)
        self.assertEqual([h for h, _ in flips], [True, False, True, False])
        for holds, event in flips:
            self.assertEqual(client.check("exists ?x (held(?x))", event).holds, holds)
        self.assertTrue(client.remove_watch("held"))


if __name__ == "__main__":
    unittest.main()
