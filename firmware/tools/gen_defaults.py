"""Compile the package's TOML defaults into a C++ header, so the embedded build and the Python
package share one source of truth.

    python gen_defaults.py --toml python/cvs_embedded/data/defaults.toml \
        --python-path python --out build/.../cvs/defaults_generated.hpp

The file is loaded and validated by the package's own loader (``cvs_embedded.config``, pure
Python): a value the package would reject fails the build with the same ConfigError naming the
key. Every key of every registered section becomes a ``constexpr`` in
``cvs::defaults::<section>``; numbers are written as exact hexadecimal literals. Derived values
that the package computes (``@property`` of a section, e.g. ``emg.dc_alpha``) are written too,
and so is every time key in microseconds (``*_s`` and ``*_ms`` keys get a ``*_us`` twin, rounded
as the package rounds them), so that C++ never re-derives a number differently.
"""
from __future__ import annotations

import argparse
import dataclasses
import hashlib
import math
import re
import struct
import sys
from pathlib import Path


def cpp_double(v: float) -> str:
    if not math.isfinite(v):
        raise ValueError(f"non-finite default {v!r}")
    return f"{float(v).hex()} /* {v!r} */"


def cpp_float32(v: float) -> str:
    f32 = struct.unpack("<f", struct.pack("<f", v))[0]
    return f"{f32.hex()}f /* {v!r} */"


def cpp_string(s: str) -> str:
    out = s.replace("\\", "\\\\").replace('"', '\\"')
    return f'"{out}"'


def emit_value(name: str, v: object) -> str:
    if isinstance(v, (tuple, list)):
        if v and all(isinstance(x, bool) for x in v):
            items, ty = ", ".join("true" if x else "false" for x in v), "bool"
        elif all(isinstance(x, int) and not isinstance(x, bool) for x in v):
            items, ty = ", ".join(str(x) for x in v), "int"
        elif all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            items, ty = ", ".join(float(x).hex() for x in v), "double"
        else:
            raise TypeError(f"cannot emit {name} = {v!r}: only arrays of numbers")
        return f"inline constexpr {ty} {name}[{len(v)}] = {{{items}}};  // {list(v)!r}"
    if isinstance(v, bool):
        return f"inline constexpr bool {name} = {'true' if v else 'false'};"
    if isinstance(v, int):
        ty = "int" if -2**31 <= v < 2**31 else "long long"
        return f"inline constexpr {ty} {name} = {v};"
    if isinstance(v, float):
        return f"inline constexpr double {name} = {cpp_double(v)};"
    if isinstance(v, str):
        return f"inline constexpr const char* {name} = {cpp_string(v)};"
    raise TypeError(f"cannot emit {name} = {v!r} ({type(v).__name__})")


def cpp_ident(name: str) -> str:
    ident = "".join(c if c.isalnum() or c == "_" else "_" for c in str(name))
    return ident if ident and not ident[0].isdigit() else "_" + ident


def emit_section(name: str, obj: object) -> list[str]:
    """A dataclass becomes a namespace; its fields constants, nested dataclasses and dicts of
    dataclasses nested namespaces (e.g. one per grasp)."""
    out = [f"namespace {cpp_ident(name)} {{"]
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        if dataclasses.is_dataclass(v):
            out.extend(emit_section(f.name, v))
            continue
        if isinstance(v, dict):
            out.append(f"namespace {cpp_ident(f.name)} {{")
            for k, item in v.items():
                if dataclasses.is_dataclass(item):
                    out.extend(emit_section(k, item))
                else:
                    out.append(emit_value(cpp_ident(k), item))
            out.append(f"}}  // namespace {cpp_ident(f.name)}")
            continue
        out.append(emit_value(f.name, v))
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            if f.name.endswith("_ms"):
                out.append(emit_value(f.name[:-3] + "_us", int(round(float(v) * 1000.0))))
            elif f.name.endswith("_s"):
                out.append(emit_value(f.name[:-2] + "_us", int(round(float(v) * 1e6))))
    derived = [n for n, a in vars(type(obj)).items() if isinstance(a, property)]
    values = []
    for pname in derived:
        pv = getattr(obj, pname)
        if isinstance(pv, (bool, int, float, str)) or (isinstance(pv, tuple) and all(isinstance(x, (int, float)) for x in pv)):
            values.append(emit_value(pname, pv))
    if values:
        out.append("// derived by the package (properties of the section)")
        out.extend(values)
    out.append(f"}}  // namespace {cpp_ident(name)}")
    return out


MEMBER = re.compile(r"^\s*([A-Za-z_][\w:]*)\s+([A-Za-z_]\w*)\s*(?:=[^;]*)?;")


def struct_members(header: Path, struct: str) -> list[tuple[str, str]]:
    """(type, name) of the data members of `struct` in a C++ header (plain `T name = v;` lines)."""
    text = header.read_text()
    m = re.search(r"\bstruct\s+" + re.escape(struct) + r"\s*\{", text)
    if not m:
        raise SystemExit(f"gen_defaults: no 'struct {struct}' in {header}")
    depth, i = 1, m.end()
    while depth and i < len(text):
        depth += {"{": 1, "}": -1}.get(text[i], 0)
        i += 1
    members = []
    for line in text[m.end():i - 1].splitlines():
        line = line.split("//")[0]
        if "(" in line:
            continue
        mm = MEMBER.match(line)
        if mm and mm.group(1) not in ("return", "using", "static"):
            members.append((mm.group(1), mm.group(2)))
    return members


def emit_struct_filler(section: str, obj: object, struct: str, header: Path) -> list[str]:
    """`make_<section>()`: the core struct with every member set from the TOML section. A member
    without a key fails the build: the embedded defaults must not silently differ from Python's."""
    keys = {f.name for f in dataclasses.fields(obj)}
    members = struct_members(header, struct)
    missing = [n for _, n in members if n not in keys]
    if missing:
        raise SystemExit(f"gen_defaults: {struct} ({header.name}) has members with no key in [{section}] of the "
                         f"TOML defaults: {', '.join(missing)}; add them to defaults.toml and the package's config")
    out = [f"/// {struct} with every member from [{section}].",
           f"inline {struct} make_{section}() noexcept {{", f"  {struct} c;"]
    for ty, name in members:
        out.append(f"  c.{name} = static_cast<{ty}>({section}::{name});")
    out += ["  return c;", "}"]
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--toml", required=True, type=Path)
    ap.add_argument("--python-path", required=True, type=Path, help="directory holding the cvs_embedded package")
    ap.add_argument("--out", required=True, type=Path)
    ap.add_argument("--struct", action="append", default=[], metavar="SECTION:STRUCT:HEADER",
                    help="also emit make_SECTION() filling the core's STRUCT (declared in HEADER)")
    args = ap.parse_args(argv)

    sys.path.insert(0, str(args.python_path.resolve()))
    from cvs_embedded import config as cfgmod  # pure Python: no compiled extension needed

    raw = args.toml.read_bytes()
    try:
        data = cfgmod._read_toml(args.toml)
        cfg = cfgmod.config_from_dict(data, source=str(args.toml))
    except cfgmod.ConfigError as exc:
        print(f"{args.toml}: {exc}", file=sys.stderr)
        return 1

    lines = [
        "// Generated from python/cvs_embedded/data/defaults.toml by firmware/tools/gen_defaults.py.",
        "// Do not edit: change the TOML file (the Python package reads the same file).",
        "#pragma once",
        "",
        *sorted({f'#include "cvs/{Path(spec.split(":", 2)[2]).name}"' for spec in args.struct}),
        "",
        "namespace cvs::defaults {",
        "",
        f"/// SHA-256 of the TOML file the values come from (the firmware prints it).",
        f"inline constexpr const char* kSourceSha256 = \"{hashlib.sha256(raw).hexdigest()}\";",
        "",
    ]
    for name, section in cfg.sections.items():
        lines.extend(emit_section(name, section))
        lines.append("")
    for spec in args.struct:
        section, struct, header = spec.split(":", 2)
        lines.extend(emit_struct_filler(section, cfg.sections[section], struct, Path(header)))
        lines.append("")
    lines.append("}  // namespace cvs::defaults")
    text = "\n".join(lines) + "\n"
    args.out.parent.mkdir(parents=True, exist_ok=True)
    if not args.out.exists() or args.out.read_text() != text:
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
