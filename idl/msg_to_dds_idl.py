#!/usr/bin/env python3
"""Writes the DDS IDL of ROS 2 .msg files, as ROS 2 names its types on DDS.

    msg_to_dds_idl.py --out FILE.idl PKG_DIR [PKG_DIR ...]

Each PKG_DIR is a ROS 2 interface package (its name is the directory's, its
messages are PKG_DIR/msg/*.msg, its services PKG_DIR/srv/*.srv). The output
is one IDL file with every message of every package, dependencies first,
following the rules of ROS 2's rosidl_generator_dds_idl (the .msg/.srv ->
.idl mapping of rosidl_adapter, then its dds_ template):

  - a message pkg/Name is the struct pkg::msg::dds_::Name_; every member
    name gets a trailing '_' (so no field collides with an IDL keyword);
  - int8 and uint8 (and byte, char) are octet; int16 short, uint16 unsigned
    short, int32 long, uint32 unsigned long, int64 long long, uint64
    unsigned long long, float32 float, float64 double, bool boolean;
  - string<=N is string<N>; T[N] an array; T[<=N] sequence<T, N>; T[]
    sequence<T>;
  - constants go into a module Name_Constants, as `const TYPE NAME_ = V;`
    (a negative int8 as its octet, V + 256); default values are dropped;
  - a service pkg/Name (srv/Name.srv, request and response parted by a line
    `---`) is two structs, pkg::srv::dds_::Name_Request_ and
    pkg::srv::dds_::Name_Response_, each made as a message of that name is
    (constants in Name_Request_Constants, ...); message types it names
    without a package are the package's own msg/ ones.

Two things are added. A service's two structs begin with the header
rmw_cyclonedds puts before every request and every reply on the wire
(rmw_cyclonedds_cpp serdata.hpp cdds_request_header_t, written first by
Serialization.cpp serialize_top_level(cdds_request_wrapper_t)): the
client's id (uint64, the instance handle of the client's request writer)
and the request's sequence number (int64), as members rmw_client_guid_ and
rmw_sequence_number_; rmw's type names them nothing and announces no type
information, so the names are sg's and the bytes are rmw's. And @final on
every struct. rmw_cyclonedds writes and reads
ROS 2 messages as final types in XCDR1 (no member headers); with @final the
types Cyclone's idlc builds from this file have exactly that encoding and
the same type information a peer built from rosidl's IDL announces.

Bounds above 65535 are refused: DDS bindings (and ROS 2's own for some
middlewares) do not take them.
"""

import argparse
import pathlib
import re
import sys

BASIC = {
    "bool": "boolean",
    "byte": "octet",
    "char": "octet",
    "int8": "octet",
    "uint8": "octet",
    "int16": "short",
    "uint16": "unsigned short",
    "int32": "long",
    "uint32": "unsigned long",
    "int64": "long long",
    "uint64": "unsigned long long",
    "float32": "float",
    "float64": "double",
}
MAX_BOUND = 65535
NAME = re.compile(r"^[a-z][a-z0-9_]*$")
CONSTANT_NAME = re.compile(r"^[A-Z][A-Z0-9_]*$")
TYPE = re.compile(
    r"^(?P<base>(?:[A-Za-z][A-Za-z0-9_]*/)?[A-Za-z][A-Za-z0-9_]*)"
    r"(?:<=(?P<strbound>\d+))?"
    r"(?:\[(?P<array>(?:<=)?\d*)\])?$"
)


class MsgError(Exception):
    pass


class Field:
    def __init__(self, idl_type, name):
        self.idl_type = idl_type
        self.name = name


# The rmw_cyclonedds request header at the start of a service's structs.
REQUEST_HEADER = [("unsigned long long", "rmw_client_guid"), ("long long", "rmw_sequence_number")]


class Message:
    def __init__(self, package, name, kind="msg"):
        self.package = package
        self.name = name
        self.kind = kind  # "msg", or "srv" for a service's request or response
        self.constants = []  # (idl type, name, literal)
        self.fields = []
        self.deps = set()  # (package, name)


def check_bound(text, where):
    n = int(text)
    if n < 1 or n > MAX_BOUND:
        raise MsgError(f"{where}: bound {n} is outside 1..{MAX_BOUND}")
    return n


def element_type(msg, base, strbound, where):
    """The IDL type of one element (no array part)."""
    if base in ("string", "wstring"):
        t = base
        if strbound is not None:
            t += "<%d>" % check_bound(strbound, where)
        return t
    if strbound is not None:
        raise MsgError(f"{where}: only strings take a <=N bound")
    if base in BASIC:
        return BASIC[base]
    if "/" in base:
        pkg, name = base.split("/")
    else:
        pkg, name = msg.package, base
    msg.deps.add((pkg, name))
    return f"{pkg}::msg::dds_::{name}_"


def literal(idl_type, ros_type, value, where):
    value = value.strip()
    if ros_type == "bool":
        return "TRUE" if value.lower() in ("true", "1") else "FALSE"
    if ros_type in ("string", "wstring") or ros_type.startswith("string<="):
        if len(value) >= 2 and value[0] == value[-1] and value[0] in "'\"":
            value = value[1:-1]
        return '"%s"' % value.replace("\\", "\\\\").replace('"', '\\"')
    if ros_type in ("float32", "float64"):
        return "%f" % float(value)
    try:
        n = int(value, 0)
    except ValueError:
        raise MsgError(f"{where}: '{value}' is not a {ros_type}") from None
    if ros_type == "int8" and n < 0:
        n += 256
    return "%d" % n


def parse(package, path):
    return parse_lines(Message(package, path.stem), path, enumerate(path.read_text(encoding="utf-8").splitlines(), 1))


def parse_srv(package, path):
    """A service's request and response, parted by a line `---`."""
    lines = list(enumerate(path.read_text(encoding="utf-8").splitlines(), 1))
    parts = [i for i, (_, raw) in enumerate(lines) if raw.split("#", 1)[0].strip() == "---"]
    if len(parts) != 1:
        raise MsgError(f"{path}: a service has one line '---' between request and response, found {len(parts)}")
    request = Message(package, path.stem + "_Request", "srv")
    response = Message(package, path.stem + "_Response", "srv")
    for m in (request, response):
        m.fields = [Field(t, n + "_") for t, n in REQUEST_HEADER]
    parse_lines(request, path, lines[: parts[0]])
    parse_lines(response, path, lines[parts[0] + 1:])
    return request, response


def parse_lines(msg, path, lines):
    for number, raw in lines:
        where = f"{path}:{number}"
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        constant = re.match(r"^(\S+)\s+([A-Za-z0-9_]+)\s*=\s*(.+)$", line)
        if constant:
            ros_type, name, value = constant.groups()
            if ros_type not in BASIC and not ros_type.startswith("string"):
                raise MsgError(f"{where}: a constant must be of a basic type, not {ros_type}")
            if not CONSTANT_NAME.match(name):
                raise MsgError(f"{where}: constant '{name}' must be upper case")
            idl_type = element_type(msg, re.sub(r"<=\d+$", "", ros_type), None, where)
            msg.constants.append((idl_type, name, literal(idl_type, ros_type, value, where)))
            continue
        parts = line.split(None, 2)  # type, name, [default]
        if len(parts) < 2:
            raise MsgError(f"{where}: expected 'TYPE NAME', got '{line}'")
        ros_type, name = parts[0], parts[1]
        m = TYPE.match(ros_type)
        if not m:
            raise MsgError(f"{where}: '{ros_type}' is not a type")
        if not NAME.match(name):
            raise MsgError(f"{where}: field '{name}' must be lower case letters, digits and '_'")
        if msg.kind == "srv" and name in (n for _, n in REQUEST_HEADER):
            raise MsgError(f"{where}: field '{name}' is the name of the rmw request header's member")
        element = element_type(msg, m.group("base"), m.group("strbound"), where)
        array = m.group("array")
        if array is None:
            msg.fields.append(Field(element, name + "_"))
        elif array == "":
            space = " " if element.endswith(">") else ""
            msg.fields.append(Field(f"sequence<{element}{space}>", name + "_"))
        elif array.startswith("<="):
            bound = check_bound(array[2:], where)
            msg.fields.append(Field(f"sequence<{element}, {bound}>", name + "_"))
        else:
            msg.fields.append(Field(element, f"{name}_[{check_bound(array, where)}]"))
    return msg


def ordered(messages):
    """Dependencies before the messages that use them."""
    done, out = set(), []

    def visit(key, chain):
        if key in done:
            return
        if key in chain:
            raise MsgError("messages depend on each other: " + " -> ".join("/".join(k) for k in chain + [key]))
        if key not in messages:
            user = "/".join(chain[-1]) if chain else "?"
            raise MsgError(f"{user} uses {key[0]}/{key[1]}, which no package given defines")
        for dep in sorted(messages[key].deps):
            visit(dep, chain + [key])
        done.add(key)
        out.append(messages[key])

    for key in sorted(messages):
        visit(key, [])
    return out


def idl_of(msg):
    lines = [f"module {msg.package} {{", f"  module {msg.kind} {{", "    module dds_ {"]
    pad = " " * 6
    if msg.constants:
        lines.append(f"{pad}module {msg.name}_Constants {{")
        for idl_type, name, value in msg.constants:
            lines.append(f"{pad}  const {idl_type} {name}_ = {value};")
        lines.append(f"{pad}}};")
    lines.append(f"{pad}@final")
    lines.append(f"{pad}struct {msg.name}_ {{")
    for f in msg.fields:
        lines.append(f"{pad}  {f.idl_type} {f.name};")
    lines.append(f"{pad}}};")
    lines += ["    };  // module dds_", f"  }};  // module {msg.kind}", f"}};  // module {msg.package}", ""]
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, type=pathlib.Path)
    ap.add_argument("packages", nargs="+", type=pathlib.Path)
    args = ap.parse_args()
    messages = {}
    services = []
    try:
        for pkg_dir in args.packages:
            files = sorted((pkg_dir / "msg").glob("*.msg"))
            srv_files = sorted((pkg_dir / "srv").glob("*.srv"))
            if not files and not srv_files:
                raise MsgError(f"{pkg_dir}: no msg/*.msg or srv/*.srv files")
            for path in files:
                msg = parse(pkg_dir.name, path)
                messages[(msg.package, msg.name)] = msg
            for path in srv_files:
                services += parse_srv(pkg_dir.name, path)
        for s in services:
            for dep in sorted(s.deps):
                if dep not in messages:
                    raise MsgError(f"{s.package}/{s.name} uses {dep[0]}/{dep[1]}, which no package given defines")
        text = ["// Generated by idl/msg_to_dds_idl.py from the .msg and .srv files of: "
                + ", ".join(p.name for p in args.packages) + ". Do not edit.", ""]
        text += [idl_of(m) for m in ordered(messages)]
        text += [idl_of(s) for s in services]
    except (MsgError, OSError, UnicodeDecodeError) as e:
        print(f"msg_to_dds_idl: {e}", file=sys.stderr)
        return 1
    new = "\n".join(text)
    if not args.out.exists() or args.out.read_text(encoding="utf-8") != new:
        args.out.write_text(new, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
