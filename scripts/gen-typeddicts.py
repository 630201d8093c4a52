#!/usr/bin/env python3
"""Generates python/trackopt/results.py: a TypedDict per object of the JSON Schemas that
`trackopt schema KIND` prints, so that the Python stubs type results from the same source as the
Rust types and the JSON outputs.

    scripts/gen-typeddicts.py            # writes python/trackopt/results.py
    scripts/gen-typeddicts.py --check    # exits 1 when the committed file differs

The binary is $TRACKOPT_BIN, else target/release/trackopt. Standard library only.
"""

from __future__ import annotations

import json
import keyword
import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "python" / "trackopt" / "results.py"

# (schema kind, the name its top-level TypedDict gets)
KINDS = [
    ("result", "SolveResult"),
    ("eval", "Evaluation"),
    ("sweep", "Sweep"),
    ("sensitivity", "Sensitivity"),
    ("calibrate", "Calibration"),
    ("validate", "Validation"),
    ("map", "MapResult"),
    ("map-raster", "RasterResult"),
    ("coverage", "CoverageFront"),
    ("metrics", "Metrics"),
    ("reproduce", "Reproduction"),
]


def schema(binary: str, kind: str) -> dict:
    text = subprocess.run([binary, "schema", kind], check=True, capture_output=True, text=True).stdout
    return json.loads(text)


class Gen:
    def __init__(self) -> None:
        # name -> (its schema, its class text); a name met again with another schema is renamed.
        self.defs: dict[str, dict] = {}
        self.classes: dict[str, str] = {}
        self.aliases: dict[str, str] = {}
        # names taken or being defined
        self.reserved: set[str] = set()

    def unique(self, name: str, body: dict, prefix: str) -> str:
        if name not in self.defs or self.defs[name] == body:
            return name
        renamed = prefix + name
        if renamed in self.defs and self.defs[renamed] != body:
            raise SystemExit(f"two different schemas are named {renamed}")
        return renamed

    def add_kind(self, kind: str, top: str, doc: dict) -> None:
        prefix = "".join(p.capitalize() for p in kind.split("-"))
        names = {n: self.unique(n, d, prefix) for n, d in doc.get("$defs", {}).items()}
        for n, d in doc.get("$defs", {}).items():
            self.define(names[n], d, names)
        body = {k: v for k, v in doc.items() if k not in ("$defs", "$schema", "title")}
        self.define(top, body, names)

    def ref(self, ref: str, names: dict[str, str]) -> str:
        return names[ref.rsplit("/", 1)[-1]]

    def type_of(self, s: dict, names: dict[str, str], hint: str) -> str:
        if s is True or s == {}:
            return "Any"
        if "$ref" in s:
            return self.ref(s["$ref"], names)
        if "const" in s:
            return f"Literal[{json.dumps(s['const'])}]"
        if "enum" in s:
            return "Literal[" + ", ".join(json.dumps(v) for v in s["enum"]) + "]"
        for key in ("anyOf", "oneOf"):
            if key in s:
                return union([self.type_of(x, names, hint) for x in s[key]])
        if "allOf" in s and len(s["allOf"]) == 1:
            return self.type_of(s["allOf"][0], names, hint)
        t = s.get("type")
        if isinstance(t, list):
            return union([self.type_of({**s, "type": x}, names, hint) for x in t])
        if t == "string":
            return "str"
        if t == "integer":
            return "int"
        if t == "number":
            return "float"
        if t == "boolean":
            return "bool"
        if t == "null":
            return "None"
        if t == "array":
            if "prefixItems" in s:
                return "Tuple[" + ", ".join(self.type_of(x, names, hint) for x in s["prefixItems"]) + "]"
            return f"List[{self.type_of(s.get('items', {}), names, hint)}]"
        if t == "object":
            if "properties" in s:
                # An inline object (an enum variant with data, `{"variant": {...}}`): named after
                # where it sits, and after its one key when it has one.
                keys = list(s["properties"])
                name = hint + (camel(keys[0]) if len(keys) == 1 else "")
                while name in self.reserved and self.defs.get(name) != s:
                    name += "Object"
                self.define(name, s, names)
                return name
            extra = s.get("additionalProperties", True)
            return f"Dict[str, {self.type_of(extra if isinstance(extra, dict) else {}, names, hint + 'Value')}]"
        return "Any"

    def define(self, name: str, s: dict, names: dict[str, str]) -> None:
        if name in self.classes or name in self.aliases:
            return
        self.reserved.add(name)
        self.defs[name] = s
        doc = s.get("description", "").strip()
        if s.get("type") == "object" and "properties" in s:
            required = set(s.get("required", []))
            props = s["properties"]
            req = [(k, v) for k, v in props.items() if k in required]
            opt = [(k, v) for k, v in props.items() if k not in required]
            for k, _ in props.items():
                if not k.isidentifier() or keyword.iskeyword(k):
                    raise SystemExit(f"{name}.{k} is no Python identifier")
            lines = []
            base = "TypedDict"
            if opt:
                lines.append(f"class _{name}Optional(TypedDict, total=False):")
                lines.append(f'    """The keys of :class:`{name}` a result may leave out."""')
                lines.append("")
                lines += [f"    {k}: {self.type_of(v, names, name + camel(k))}" for k, v in opt]
                lines.append("")
                lines.append("")
                base = f"_{name}Optional"
            lines.append(f"class {name}({base}):")
            lines.append(f'    """{docstring(doc or name)}"""')
            lines.append("")
            lines += [f"    {k}: {self.type_of(v, names, name + camel(k))}" for k, v in req]
            if not req:
                lines.append("    pass")
            self.classes[name] = "\n".join(lines)
        else:
            self.aliases[name] = f"{name} = {self.type_of(s, names, name)}"
            if doc:
                self.aliases[name] += f"\n\"\"\"{docstring(doc)}\"\"\""


def alias_order(aliases: dict[str, str]) -> list[str]:
    done: list[str] = []

    def visit(name: str, path: tuple[str, ...]) -> None:
        if name in done:
            return
        if name in path:
            raise SystemExit(f"the aliases {' -> '.join(path + (name,))} name each other")
        rhs = aliases[name].split("\n", 1)[0].split(" = ", 1)[1]
        for other in sorted(aliases):
            if other != name and re.search(rf"\b{other}\b", rhs):
                visit(other, path + (name,))
        done.append(name)

    for n in sorted(aliases):
        visit(n, ())
    return done


def camel(key: str) -> str:
    return "".join(p.capitalize() for p in key.split("_"))


def union(types: list[str]) -> str:
    seen = []
    for t in types:
        if t not in seen:
            seen.append(t)
    if "None" in seen and len(seen) == 2:
        other = [t for t in seen if t != "None"][0]
        return f"Optional[{other}]"
    return seen[0] if len(seen) == 1 else "Union[" + ", ".join(seen) + "]"


def docstring(text: str) -> str:
    return text.replace("\\", "\\\\").replace('"""', "'''").replace("\n", "\n    ")


def generate(binary: str) -> str:
    g = Gen()
    for kind, top in KINDS:
        g.add_kind(kind, top, schema(binary, kind))
    head = '''"""The results of trackopt as TypedDicts: one per object of the JSON Schemas that
``trackopt schema KIND`` prints (``result``, ``eval``, ``sweep``, ``sensitivity``, ``calibrate``,
``validate``, ``map``, ``map-raster``, ``coverage``, ``metrics``).

Generated by scripts/gen-typeddicts.py from the Rust types; do not edit. Every result carries
``schema_version`` ("MAJOR.MINOR", docs/MODEL.md §9).
"""

from __future__ import annotations

from typing import Any, Dict, List, Literal, Optional, Tuple, TypedDict, Union

'''
    # The classes first (their annotations are strings, so they may name what follows), then the
    # aliases, each after the aliases it names (an alias is evaluated where it stands).
    body = [g.classes[n] for n in sorted(g.classes)] + [g.aliases[n] for n in alias_order(g.aliases)]
    exported = sorted(set(g.aliases) | set(g.classes))
    all_ = "__all__ = [\n" + "".join(f'    "{n}",\n' for n in exported) + "]\n"
    return head + all_ + "\n\n" + "\n\n\n".join(body) + "\n"


def main() -> int:
    binary = os.environ.get("TRACKOPT_BIN") or str(ROOT / "target" / "release" / "trackopt")
    text = generate(binary)
    compile(text, str(OUT), "exec")  # the generated module is valid Python
    if "--check" in sys.argv[1:]:
        if OUT.read_text() != text:
            print(f"{OUT.relative_to(ROOT)} differs from a fresh generation: run scripts/gen-typeddicts.py", file=sys.stderr)
            return 1
        return 0
    OUT.write_text(text)
    print(f"wrote {OUT.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
