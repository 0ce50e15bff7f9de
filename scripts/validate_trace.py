#!/usr/bin/env python3
"""Validates acrl-traces against docs/acrl-trace.schema.json (JSON Schema 2020-12).

    python3 scripts/validate_trace.py FILE...           # one line per file
    python3 scripts/validate_trace.py --json FILE...    # one JSON object per file

A trace is JSON Lines; the schema describes the whole trace as the JSON array
of its lines' objects, header first (docs/trace-format.md, "The JSON Schema").
This driver reads each file by the format's line rules, the ones `acrl
crosscheck` applies: UTF-8; one JSON value per line, `\\n` or `\\r\\n` ended;
a byte-order mark allowed before line 1; blank lines only at the end; a last
line without a newline only when it is complete; no NaN or Infinity, and no
number beyond a finite double (1e400 is JSON syntax, but no reader in IEEE
arithmetic can hold it). A file that breaks them is "unparsable": there is no
JSON document to validate. Otherwise the array goes to the schema: "valid" or
"invalid", with each error's line (an error about the file as a whole, such
as "no steps", has none).

Exit status: 0 when every file is valid, 1 when one is invalid, 2 when one is
unparsable or unreadable. Needs the `jsonschema` package (4.10 or later:
Debian's python3-jsonschema, or `pip install jsonschema`). The whole trace is
held in memory. What the schema cannot express (an index below n_features, a
number inside f32's range, …) is checked by `acrl crosscheck` only.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

SCHEMA = Path(__file__).resolve().parent.parent / "docs" / "acrl-trace.schema.json"


class Unparsable(Exception):
    """The file is not a sequence of JSON lines: (line, reason)."""

    def __init__(self, line: int, reason: str):
        super().__init__(f"line {line}: {reason}")
        self.line = line
        self.reason = reason


def _no_constant(token: str):
    raise ValueError(f"`{token}` is not a JSON number (JSON has no NaN or Infinity)")


def _finite_float(text: str) -> float:
    x = float(text)
    if not math.isfinite(x):
        raise ValueError(f"{text} is beyond a finite double")
    return x


def _finite_int(text: str) -> int:
    n = int(text)
    if abs(n) > sys.float_info.max:
        raise ValueError(f"{text[:20]}… is beyond a finite double")
    return n


def read_lines(data: bytes) -> list:
    """The file's lines as parsed JSON values, by the format's line rules."""
    pieces = data.split(b"\n")
    terminated = [True] * (len(pieces) - 1) + [False]
    if pieces and pieces[-1] == b"":
        pieces.pop()
        terminated.pop()
    values = []
    blank_at = None
    for n, (raw, ended) in enumerate(zip(pieces, terminated), start=1):
        if raw.endswith(b"\r"):
            raw = raw[:-1]
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as e:
            raise Unparsable(n, f"not valid UTF-8 (byte {e.start + 1} of the line)") from None
        if n == 1 and text.startswith("\ufeff"):
            text = text[1:]
        if not text.strip():
            blank_at = blank_at or n
            continue
        if blank_at is not None:
            raise Unparsable(blank_at, "empty line (JSON Lines has one object on every line)")
        try:
            values.append(json.loads(text, parse_constant=_no_constant,
                                     parse_float=_finite_float, parse_int=_finite_int))
        except ValueError as e:
            what = "truncated last line" if not ended else "invalid JSON"
            raise Unparsable(n, f"{what}: {e}") from None
    return values


# The schema's rules about the trace as a whole, in the reader's words
# (jsonschema's own messages print the whole array).
WHOLE_TRACE = {
    "minItems": "no steps after the header: nothing to compare (a trace needs at least one step)",
    "contains": "no step reports a value to compare (v, mu, sigma, delta, r_bar, sum_*): nothing to compare",
}


def _message(err) -> str:
    if not err.absolute_path and err.validator in WHOLE_TRACE:
        return WHOLE_TRACE[err.validator] if err.instance else "empty file: expected the header on line 1"
    m = err.message
    return m if len(m) <= 300 else m[:300] + "…"


def validate(path: Path, validator) -> dict:
    """{"file", "status": "valid" | "invalid" | "unparsable", "errors": [{"line", "path", "message"}]}."""
    try:
        lines = read_lines(path.read_bytes())
    except OSError as e:
        return dict(file=str(path), status="unparsable",
                    errors=[dict(line=None, path="", message=f"cannot read: {e}")])
    except Unparsable as e:
        return dict(file=str(path), status="unparsable",
                    errors=[dict(line=e.line, path="", message=e.reason)])
    errors = []
    for err in sorted(validator.iter_errors(lines), key=lambda e: list(map(str, e.absolute_path))):
        where = list(err.absolute_path)
        line = where[0] + 1 if where and isinstance(where[0], int) else None
        errors.append(dict(line=line, path="/".join(map(str, where[1:])), message=_message(err)))
    return dict(file=str(path), status="invalid" if errors else "valid", errors=errors)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("files", nargs="+", type=Path)
    p.add_argument("--json", action="store_true", help="one JSON object per file")
    p.add_argument("--schema", type=Path, default=SCHEMA, help="the schema (default: %(default)s)")
    args = p.parse_args(argv)
    from jsonschema import Draft202012Validator

    schema = json.loads(args.schema.read_text(encoding="utf-8"))
    Draft202012Validator.check_schema(schema)
    validator = Draft202012Validator(schema)
    status = 0
    for path in args.files:
        result = validate(path, validator)
        status = max(status, {"valid": 0, "invalid": 1, "unparsable": 2}[result["status"]])
        if args.json:
            print(json.dumps(result, ensure_ascii=False))
        elif result["status"] == "valid":
            print(f"{path}: valid")
        else:
            for e in result["errors"]:
                at = f"{path}:{e['line']}" if e["line"] else str(path)
                field = f" `{e['path']}`" if e["path"] else ""
                print(f"{at}: {result['status']}{field}: {e['message']}")
    return status


if __name__ == "__main__":
    sys.exit(main())
