#!/usr/bin/env python3
"""A pose server for sg-bridge-tcp, in CoppeliaSim through PyRep.

It opens a CoppeliaSim scene, steps the simulation, and after every step sends
one frame to the connected client (sg-bridge-tcp), as the thesis's PyRep
script did: the simulation time, then for each object x, y, z (metres, world
frame) and CoppeliaSim's Euler angles alpha, beta, gamma (radians, as
get_orientation() returns them: R = Rx(alpha) Ry(beta) Rz(gamma)), and after
the gripper's pose its open amount (PyRep's Gripper.get_open_amount(): 1 open,
0 closed). The matching map is thesis_cell_map.toml beside this file; the
protocol is docs/BRIDGE.md.

    python3 sg_pyrep_server.py --scene my_cell.ttt [--port 5005] [--headless]
    sg-bridge-tcp --connect 127.0.0.1:5005 --map sources/pyrep/thesis_cell_map.toml

Needs CoppeliaSim and PyRep (https://github.com/stepjam/PyRep; COPPELIASIM_ROOT
set as its README says). The scene must hold objects named as --objects lists
(by default the thesis's gripper_1, cube_1, cube_2, cone_1) and, for the
gripper state, a PyRep gripper model (a Franka Panda gripper by default). The
positions sent are the objects' frames: for CoppeliaSim's primitive shapes
that is the bounding-box centre sg expects (docs/SEMANTICS.md "Model"); for the gripper use a
dummy at the tool centre point between the fingers (Panda_tip in PyRep's
Panda model: pass --objects Panda_tip=gripper_1,...).

Your robot's motion goes in move_robot() below (the thesis scripted its
pick-and-place there); as shipped the robot stays still and the scene's own
scripts, if any, move things.
"""

import argparse
import socket
import struct
import sys

DEFAULT_OBJECTS = "gripper_1,cube_1,cube_2,cone_1"


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scene", help="the CoppeliaSim scene (.ttt) to open")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (default 127.0.0.1; 0.0.0.0 for other hosts)")
    p.add_argument("--port", type=int, default=5005, help="TCP port to listen on (default 5005)")
    p.add_argument("--framing", choices=["newline", "length"], default="newline",
                   help="newline: one frame a line; length: 4-byte big-endian length, then the frame "
                        "(must match sg-bridge-tcp --framing)")
    p.add_argument("--objects", default=DEFAULT_OBJECTS,
                   help="scene objects in frame order, comma-separated; SCENE_NAME=ID sends the scene "
                        "object under the map's id (the map lists the ids in the same order); "
                        "default: " + DEFAULT_OBJECTS)
    p.add_argument("--gripper-id", default="gripper_1",
                   help="the id after whose pose the gripper's open amount goes (default gripper_1; "
                        "'' for none: then the map says gripper_state = \"none\")")
    p.add_argument("--gripper-model", default="panda",
                   help="the PyRep gripper class: panda, baxter, jaco, mico, robotiq85 (default panda)")
    p.add_argument("--steps", type=int, default=0,
                   help="stop after this many simulation steps (default 0: run until interrupted)")
    p.add_argument("--headless", action="store_true", help="run CoppeliaSim without its window")
    return p.parse_args(argv)


def make_gripper(model):
    """The PyRep gripper of the scene (PyRep finds it by its model's name)."""
    if model == "panda":
        from pyrep.robots.end_effectors.panda_gripper import PandaGripper
        return PandaGripper()
    if model == "baxter":
        from pyrep.robots.end_effectors.baxter_gripper import BaxterGripper
        return BaxterGripper()
    if model == "jaco":
        from pyrep.robots.end_effectors.jaco_gripper import JacoGripper
        return JacoGripper()
    if model == "mico":
        from pyrep.robots.end_effectors.mico_gripper import MicoGripper
        return MicoGripper()
    if model == "robotiq85":
        from pyrep.robots.end_effectors.robotiq85_gripper import Robotiq85Gripper
        return Robotiq85Gripper()
    raise SystemExit("unknown --gripper-model %r" % model)


def encode(numbers, framing):
    """One frame: the numbers as text (repr keeps every digit of a float)."""
    payload = ",".join(repr(float(v)) for v in numbers).encode("ascii")
    if framing == "length":
        return struct.pack(">I", len(payload)) + payload
    return payload + b"\n"


def move_robot(step, gripper):
    """Your motion code: called once before every simulation step.

    E.g. with an arm `Panda()`: arm.get_linear_path(position=..., quaternion=...)
    then path.step() per call; gripper.actuate(0.0, 0.2) closes (call it on
    each step until it returns True), gripper.actuate(1.0, 0.2) opens.
    """
    del step, gripper


def main(argv):
    args = parse_args(argv)
    if not args.scene:
        print("sg_pyrep_server.py: --scene SCENE.ttt is required (see --help)", file=sys.stderr)
        return 2
    # PyRep is imported here, so that --help works without it.
    from pyrep import PyRep
    from pyrep.objects.object import Object

    entries = []  # (scene name, id)
    for item in args.objects.split(","):
        name, _, ident = item.strip().partition("=")
        entries.append((name, ident or name))

    pr = PyRep()
    pr.launch(args.scene, headless=args.headless)
    pr.start()
    try:
        objects = [(Object.get_object(name), ident) for name, ident in entries]
        gripper = make_gripper(args.gripper_model) if args.gripper_id else None
        dt = pr.get_simulation_timestep()

        server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        server.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        server.bind((args.host, args.port))
        server.listen(1)
        print("sg_pyrep_server.py: listening on %s:%d (%s framing), %d objects"
              % (args.host, args.port, args.framing, len(objects)), file=sys.stderr)
        step = 0
        while args.steps == 0 or step < args.steps:
            client, peer = server.accept()
            client.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            print("sg_pyrep_server.py: client %s:%d connected" % peer, file=sys.stderr)
            try:
                while args.steps == 0 or step < args.steps:
                    move_robot(step, gripper)
                    pr.step()
                    step += 1
                    numbers = [step * dt]  # simulation time, seconds (the map's time = "s")
                    for obj, ident in objects:
                        numbers.extend(obj.get_position())     # x, y, z in the world frame, metres
                        numbers.extend(obj.get_orientation())  # alpha, beta, gamma, radians
                        if gripper is not None and ident == args.gripper_id:
                            amounts = gripper.get_open_amount()  # per finger joint, 1 open .. 0 closed
                            numbers.append(sum(amounts) / len(amounts))
                    client.sendall(encode(numbers, args.framing))
            except (BrokenPipeError, ConnectionResetError):
                # The bridge went away; it reconnects with back-off.
                print("sg_pyrep_server.py: client gone; waiting for the next", file=sys.stderr)
            finally:
                client.close()
        server.close()
    except KeyboardInterrupt:
        pass
    finally:
        pr.stop()
        pr.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
