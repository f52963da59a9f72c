#!/usr/bin/python3
"""The summary.json of a real short plane_shear run validates against docs/plane_shear.schema.json
(jsonschema, draft 2020-12), and the schema refuses a summary with a key missing, a value of the
wrong type, a sentinel -1, a null where none is allowed, an unknown key, another program's name or
no schema_version (so a schema that accepts anything fails this test); an incline summary is not a
plane_shear one."""
import argparse
import copy
import json
import os
import shutil
import subprocess
import sys

import jsonschema

ap = argparse.ArgumentParser()
ap.add_argument("--plane-shear", required=True)
ap.add_argument("--schema", required=True)
ap.add_argument("--incline-summary", required=True, help="a committed summary.json of the incline program")
ap.add_argument("--work", required=True)
a = ap.parse_args()

validator = jsonschema.Draft202012Validator(json.load(open(a.schema)))
jsonschema.Draft202012Validator.check_schema(validator.schema)
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def errors(doc):
    errs = list(validator.iter_errors(doc))
    if not errs:
        return []
    b = jsonschema.exceptions.best_match(errs)
    return ["%s: %s" % ("/".join(map(str, b.absolute_path)) or "(top)", b.message[:200])]


shutil.rmtree(a.work, ignore_errors=True)
out = os.path.join(a.work, "run")
p = subprocess.run([a.plane_shear, "--lx", "5", "--ly", "5", "--H", "6", "--V", "0.5", "--transient-strain", "1",
                    "--measure-strain", "2", "--quiet", "--out", out], capture_output=True, text=True)
if p.returncode != 0:
    sys.exit("plane_shear failed (%d):\n%s%s" % (p.returncode, p.stdout, p.stderr))
s = json.load(open(os.path.join(out, "summary.json")))

e = errors(s)
check(not e, "plane_shear summary validates%s" % ("" if not e else ": " + e[0]))
check(s.get("schema_version") == 1 and type(s["schema_version"]) is int, "schema_version is the integer 1")
check(len(s["results"]["blocks"]["mu"]) == s["parameters"]["blocks"], "one mu per block")


def broken(doc, path, change):
    d = copy.deepcopy(doc)
    at = d
    for k in path[:-1]:
        at = at[k]
    change(at, path[-1])
    return d


def drop(o, k):
    del o[k]


def setter(v):
    def f(o, k):
        o[k] = v
    return f


for what, path, change in [
        ("key missing", ["results", "mu"], drop),
        ("error bar missing", ["results", "mu_error"], drop),
        ("schema_version missing", ["schema_version"], drop),
        ("schema_version as a string", ["schema_version"], setter("1")),
        ("another program", ["program"], setter("rheodem incline")),
        ("number as a string", ["results", "phi"], setter("0.6")),
        ("null where none is allowed", ["parameters", "pressure_Pa"], setter(None)),
        ("sentinel -1 for a count", ["run", "steps"], setter(-1)),
        ("boolean as a number", ["system", "compressed"], setter(1)),
        ("unknown key", ["results", "mu_typo"], setter(0.4)),
        ("unknown block key", ["results", "blocks", "gap"], setter([1.0])),
        ("a string in the block values", ["results", "blocks", "mu"], setter(["0.4"]))]:
    check(bool(errors(broken(s, path, change))), "summary with %s (%s) is refused" % (what, ".".join(path)))
check(all(v is None or isinstance(v, (int, float)) for v in s["results"].values() if not isinstance(v, dict)),
      "results are numbers or null")
check(bool(errors(json.load(open(a.incline_summary)))), "an incline summary is refused")

if failures:
    sys.exit("%d check(s) failed" % len(failures))
