#!/usr/bin/env python3
"""Reads the message IDL files, enforces the interop rules, and writes the small C++ headers that
sit on top of fastddsgen's output: per-package aliases (geometry_msgs::msg::PoseStamped for
geometry_msgs::msg::dds_::PoseStamped_), a list of every message type, and random fillers used
by the tests and benchmarks. Nothing here is per-type hand-written code: add a struct to an IDL
file and everything below follows.

The IDL subset is deliberately small (what both fastddsgen 2.3 and Cyclone's idlc 0.10 handle
identically on the wire): modules, @final structs, @key members, consts, primitives, string,
sequence<T[,N]>, fixed arrays and nested structs. Anything else is refused with file:line.
"""
import argparse
import os
import re
import sys

PRIMITIVES = {
    # IDL type: (C++ type, CDR size in bytes)
    "boolean": ("bool", 1), "octet": ("uint8_t", 1), "char": ("char", 1),
    "int8": ("int8_t", 1), "uint8": ("uint8_t", 1),
    "int16": ("int16_t", 2), "uint16": ("uint16_t", 2), "short": ("int16_t", 2),
    "int32": ("int32_t", 4), "uint32": ("uint32_t", 4), "long": ("int32_t", 4),
    "int64": ("int64_t", 8), "uint64": ("uint64_t", 8),
    "float": ("float", 4), "double": ("double", 8),
}
# Constructs one generator or the other rejects, crashes on, or encodes differently.
FORBIDDEN = {
    "map": "maps are not supported by both generators",
    "wstring": "wide strings are not supported by both generators",
    "wchar": "wide chars are not supported by both generators",
    "any": "'any' is not supported by both generators",
    "bitset": "bitsets are not supported by both generators",
    "union": "unions are outside the interoperable subset",
    "enum": "use integer constants (<Type>_Constants), as rosidl does",
    "typedef": "typedefs are outside the interoperable subset",
}
RESERVED_MEMBER_NAMES = {"in", "out", "inout", "sequence", "string", "module", "struct", "key"}
FORBIDDEN_ANNOTATIONS = {"appendable": "XCDR2 only in Cyclone: never matches Fast DDS 2.9",
                         "mutable": "XCDR2 only in Cyclone: never matches Fast DDS 2.9",
                         "optional": "forces XCDR2 in Cyclone"}


class IdlError(Exception):
    pass


class Member:
    def __init__(self, type_name, name, dims, is_key, line):
        self.type_name, self.name, self.dims, self.is_key, self.line = type_name, name, dims, is_key, line


class Struct:
    def __init__(self, scope, name, members, path, line):
        self.scope, self.name, self.members, self.path, self.line = scope, name, members, path, line

    @property
    def full(self):
        return "::".join(self.scope + [self.name])


def strip_comments(text):
    # Keep newlines so that line numbers stay right.
    text = re.sub(r"/\*.*?\*/", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


TOKEN = re.compile(r"\s*(::|<|>|\{|\}|;|,|\[|\]|=|@[A-Za-z_]\w*(?:\([^)]*\))?|[A-Za-z_]\w*|-?[0-9][\w.]*|\"[^\"]*\")")


def tokenize(text, path):
    tokens = []
    for lineno, line in enumerate(text.split("\n"), 1):
        if line.strip().startswith("#"):
            continue
        pos = 0
        while pos < len(line):
            if line[pos:].strip() == "":
                break
            m = TOKEN.match(line, pos)
            if not m:
                raise IdlError(f"{path}:{lineno}: cannot read '{line[pos:].strip()}'")
            tokens.append((m.group(1), lineno))
            pos = m.end()
    return tokens


class Parser:
    def __init__(self, path):
        self.path = path
        with open(path) as f:
            self.toks = tokenize(strip_comments(f.read()), path)
        self.i = 0
        self.structs, self.consts = [], []

    def error(self, msg, line=None):
        line = line if line is not None else (self.toks[self.i][1] if self.i < len(self.toks) else 0)
        raise IdlError(f"{self.path}:{line}: {msg}")

    def peek(self):
        return self.toks[self.i][0] if self.i < len(self.toks) else None

    def take(self, expected=None):
        if self.i >= len(self.toks):
            self.error("unexpected end of file")
        tok, line = self.toks[self.i]
        if expected is not None and tok != expected:
            self.error(f"expected '{expected}', found '{tok}'")
        self.i += 1
        return tok

    def scoped_name(self):
        parts = [self.take()]
        while self.peek() == "::":
            self.take("::")
            parts.append(self.take())
        return "::".join(parts)

    def parse(self):
        self.body([], top=True)
        return self

    def body(self, scope, top=False):
        while self.peek() is not None and (top or self.peek() != "}"):
            annotations = []
            while self.peek() and self.peek().startswith("@"):
                annotations.append((self.take()[1:].split("(")[0], self.toks[self.i - 1][1]))
            tok = self.peek()
            if tok in FORBIDDEN:
                self.error(f"'{tok}': {FORBIDDEN[tok]}")
            if tok == "module":
                self.take()
                name = self.take()
                self.take("{")
                self.body(scope + [name])
                self.take("}")
                self.take(";")
            elif tok == "struct":
                self.struct(scope, annotations)
            elif tok == "const":
                self.take()
                ctype = self.take()
                name = self.take()
                self.take("=")
                value = self.take()
                self.take(";")
                self.consts.append((scope, ctype, name, value))
            else:
                self.error(f"unexpected '{tok}'")

    def struct(self, scope, annotations):
        line = self.toks[self.i][1]
        names = [a for a, _ in annotations]
        for a, aline in annotations:
            if a in FORBIDDEN_ANNOTATIONS:
                self.error(f"@{a}: {FORBIDDEN_ANNOTATIONS[a]}; use @final", aline)
        if "final" not in names:
            self.error("every struct must be @final (plain CDR / XCDR1 on both vendors)")
        self.take("struct")
        name = self.take()
        self.take("{")
        members = []
        while self.peek() != "}":
            is_key = False
            while self.peek().startswith("@"):
                ann = self.take()[1:].split("(")[0]
                if ann == "key":
                    is_key = True
                elif ann in FORBIDDEN_ANNOTATIONS:
                    self.error(f"@{ann}: {FORBIDDEN_ANNOTATIONS[ann]}")
                else:
                    self.error(f"annotation @{ann} is outside the interoperable subset")
            mline = self.toks[self.i][1]
            mtype = self.type_spec()
            mname = self.take()
            dims = []
            while self.peek() == "[":
                self.take("[")
                dims.append(int(self.take()))
                self.take("]")
            self.take(";")
            if mname.lower() in RESERVED_MEMBER_NAMES:
                self.error(f"member name '{mname}' is a keyword for one of the generators", mline)
            members.append(Member(mtype, mname, dims, is_key, mline))
        self.take("}")
        self.take(";")
        if not name.endswith("_") or scope[-1:] != ["dds_"] or scope[-2:-1] != ["msg"]:
            self.error(f"struct {name}: ROS 2 wire naming needs <pkg>::msg::dds_::<Type>_", line)
        self.structs.append(Struct(scope, name, members, self.path, line))

    def type_spec(self):
        tok = self.peek()
        if tok == "sequence":
            self.take()
            self.take("<")
            elem = self.type_spec()
            bound = None
            if self.peek() == ",":
                self.take(",")
                bound = int(self.take())
            self.take(">")
            return ("sequence", elem, bound)
        if tok == "string":
            self.take()
            if self.peek() == "<":
                self.error("bounded strings map to different C++ types in the two generators; use string")
            return ("string",)
        if tok in FORBIDDEN:
            self.error(f"'{tok}': {FORBIDDEN[tok]}")
        if tok in PRIMITIVES:
            self.take()
            return ("primitive", tok)
        if tok in ("long", "unsigned"):
            self.error("write sized integer types (int32, uint64, ...)")
        return ("struct", self.scoped_name())


class Model:
    def __init__(self, parsers):
        self.structs = {}
        self.by_file = {}
        for p in parsers:
            for s in p.structs:
                if s.full in self.structs:
                    raise IdlError(f"{s.path}:{s.line}: {s.full} is defined twice")
                self.structs[s.full] = s
                self.by_file.setdefault(p.path, []).append(s)
        for s in self.structs.values():
            type_names = {t.name.lower() for t in self.structs.values() if t.scope == s.scope}
            for m in s.members:
                if m.name.lower() in type_names:
                    raise IdlError(f"{s.path}:{m.line}: member '{m.name}' is named like a type of its module")
                self.resolve(m.type_name, s, m.line)
            self.check_key(s)

    def resolve(self, t, s, line):
        if t[0] == "sequence":
            self.resolve(t[1], s, line)
        elif t[0] == "struct" and t[1] not in self.structs:
            raise IdlError(f"{s.path}:{line}: unknown type {t[1]} (write it fully qualified)")

    def check_key(self, s):
        size = 0
        for m in s.members:
            if not m.is_key:
                continue
            if m.type_name[0] != "primitive" or m.dims:
                raise IdlError(f"{s.path}:{m.line}: key '{m.name}' must be a primitive "
                               "(Cyclone rebuilds Fast DDS disposes only from fixed keys of <=16 bytes)")
            width = PRIMITIVES[m.type_name[1]][1]
            size = (size + width - 1) // width * width + width
        if size > 16:
            raise IdlError(f"{s.path}:{s.line}: key of {s.name} is {size} bytes; at most 16 are allowed")


def cpp_type(t):
    if t[0] == "primitive":
        return PRIMITIVES[t[1]][0]
    if t[0] == "string":
        return "std::string"
    if t[0] == "sequence":
        return f"std::vector<{cpp_type(t[1])}>"
    return "::" + t[1]


def fill_statement(expr, t, dims, depth=0):
    """C++ that fills `expr` (an lvalue of IDL type t with array dims) with random content."""
    ind = "    " * (depth + 1)
    if dims:
        v = f"i{depth}"
        inner = fill_statement(f"{expr}[{v}]", t, dims[1:], depth + 1)
        return f"{ind}for (size_t {v} = 0; {v} < {dims[0]}; ++{v}) {{\n{inner}{ind}}}\n"
    if t[0] == "primitive":
        return f"{ind}{expr} = rng.value<{PRIMITIVES[t[1]][0]}>();\n"
    if t[0] == "string":
        return f"{ind}{expr} = rng.text();\n"
    if t[0] == "struct":
        return f"{ind}fill_random({expr}, rng);\n"
    elem = t[1]
    bound = t[2] if t[2] is not None else 0
    v = f"n{depth}"
    long_seq = elem[0] == "primitive" and PRIMITIVES[elem[1]][1] == 1
    inner = fill_statement(f"{expr}[{v}]", elem, [], depth + 1)
    return (f"{ind}{expr}.resize(rng.length({bound}, {'true' if long_seq else 'false'}));\n"
            f"{ind}for (size_t {v} = 0; {v} < {expr}.size(); ++{v}) {{\n{inner}{ind}}}\n")


def write_if_changed(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    if os.path.exists(path):
        with open(path) as f:
            if f.read() == text:
                return
    with open(path, "w") as f:
        f.write(text)


HEADER = "// Generated by cmake/msggen.py from idl/{src}. Do not edit.\n#pragma once\n"

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def flattened_idl(path, by_name, seen=None):
    """The IDL of `path` with every file it includes ahead of it, preprocessor lines removed:
    one self-contained text, as MCAP's omgidl schema encoding wants it."""
    seen = set() if seen is None else seen
    if path in seen:
        return ""
    seen.add(path)
    with open(path) as f:
        text = f.read()
    out = ""
    for inc in INCLUDE.findall(text):
        dep = by_name.get(inc)
        if dep is None:
            raise IdlError(f"{path}: includes {inc}, which is not among the IDL files")
        out += flattened_idl(dep, by_name, seen)
    body = "\n".join(line for line in text.split("\n") if not line.lstrip().startswith("#"))
    return out + f"// ---- {os.path.basename(path)}\n" + body.strip() + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True, help="output include directory")
    ap.add_argument("--check-only", action="store_true", help="validate the IDL and write nothing")
    ap.add_argument("idl", nargs="+")
    args = ap.parse_args()
    try:
        model = Model([Parser(p).parse() for p in args.idl])
    except IdlError as e:
        print(f"msggen: error: {e}", file=sys.stderr)
        return 1
    if args.check_only:
        return 0

    all_includes, all_types, fill_decls, fill_defs = [], [], [], []
    by_name = {os.path.basename(p): p for p in args.idl}
    schema_texts, schema_entries = [], []
    for path in args.idl:
        pkg = os.path.splitext(os.path.basename(path))[0]
        structs = model.by_file.get(path, [])
        lines = [HEADER.format(src=os.path.basename(path)), f'#include "{pkg}.h"  // fastddsgen output\n']
        namespaces = {}
        for s in structs:
            namespaces.setdefault("::".join(s.scope[:-1]), []).append(s)
        for ns, items in namespaces.items():
            lines.append(f"\nnamespace {ns} {{\n")
            for s in items:
                lines.append(f"using {s.name[:-1]} = dds_::{s.name};\n")
            lines.append(f"}}  // namespace {ns}\n")
        write_if_changed(os.path.join(args.out, "aeroact", "msg", f"{pkg}.hpp"), "".join(lines))
        all_includes.append(f'#include "aeroact/msg/{pkg}.hpp"\n')
        try:
            text = flattened_idl(path, by_name)
        except IdlError as e:
            print(f"msggen: error: {e}", file=sys.stderr)
            return 1
        schema_texts.append(f'const char* const k_{pkg} = R"aeroact_idl({text})aeroact_idl";\n')
        for s in structs:
            schema_entries.append(f'    {{"{s.full}", k_{pkg}}},\n')
        for s in structs:
            all_types.append("::" + s.full)
            fill_decls.append(f"void fill_random(::{s.full}& msg, RandomSource& rng);\n")
            body = "".join(fill_statement(f"msg.{m.name}()", m.type_name, m.dims) for m in s.members)
            fill_defs.append(f"void fill_random(::{s.full}& msg, RandomSource& rng) {{\n{body}}}\n\n")

    write_if_changed(os.path.join(args.out, "aeroact", "msg", "all.hpp"),
                     HEADER.format(src="*.idl") + "".join(all_includes) +
                     "\n#include <tuple>\n\nnamespace aeroact::msg {\n"
                     "// Every struct of every IDL file, for tests that must cover all of them.\n"
                     f"using AllMessageTypes = std::tuple<\n    {', '.join(all_types)}>;\n"
                     "}  // namespace aeroact::msg\n")
    write_if_changed(os.path.join(args.out, "aeroact", "msg", "schemas.cpp"),
                     "// Generated by cmake/msggen.py. Do not edit.\n"
                     '#include "aeroact/msg/schemas.hpp"\n\nnamespace aeroact::msg {\nnamespace {\n' +
                     "".join(schema_texts) + "}  // namespace\n\n"
                     "const std::vector<IdlSchema>& idl_schemas() {\n"
                     "  static const std::vector<IdlSchema> schemas{\n" + "".join(schema_entries) +
                     "  };\n  return schemas;\n}\n}  // namespace aeroact::msg\n")
    write_if_changed(os.path.join(args.out, "aeroact", "msg", "random_fill.hpp"),
                     HEADER.format(src="*.idl") + '#include "aeroact/msg/all.hpp"\n'
                     '#include "aeroact/msg/random_source.hpp"\n\n'
                     "namespace aeroact::msg {\n" + "".join(fill_decls) + "}  // namespace aeroact::msg\n")
    write_if_changed(os.path.join(args.out, "aeroact", "msg", "random_fill.cpp"),
                     "// Generated by cmake/msggen.py. Do not edit.\n"
                     '#include "aeroact/msg/random_fill.hpp"\n\nnamespace aeroact::msg {\n' +
                     "".join(fill_defs) + "}  // namespace aeroact::msg\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
