#!/usr/bin/python3
"""The summaries of a real short incline run and of rheodem-analyse on its dump validate against
docs/summary.schema.json (jsonschema, draft 2020-12); a flow that never became steady has a null
steady_since_s; a run stopped by a fault exits with 3 and its partial summary names the fault; and the schema refuses a summary with a key missing, a value of the wrong type,
a sentinel -1, a null where none is allowed, an unknown key, or the old layout without
schema_version (so a schema that accepts anything fails this test)."""
import argparse
import copy
import json
import os
import shutil
import subprocess
import sys

import jsonschema

ap = argparse.ArgumentParser()
ap.add_argument("--incline", required=True)
ap.add_argument("--analyse", required=True)
ap.add_argument("--schema", required=True)
ap.add_argument("--legacy", required=True, help="a committed summary.json of the layout before schema_version")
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
    """The most relevant error first (inside the oneOf branch that fits best), with its path."""
    errs = list(validator.iter_errors(doc))
    if not errs:
        return []
    b = jsonschema.exceptions.best_match(errs)
    return ["%s: %s" % ("/".join(map(str, b.absolute_path)) or "(top)", b.message[:200])] + [e.message for e in errs]


def run(args):
    p = subprocess.run(args, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit("%s failed (%d):\n%s%s" % (args[0], p.returncode, p.stdout, p.stderr))


shutil.rmtree(a.work, ignore_errors=True)
inc, ana = os.path.join(a.work, "incline"), os.path.join(a.work, "analyse")
# a transient too short for the detector to call the flow steady; 20 dump frames
run([a.incline, "--lx", "6", "--ly", "6", "--H", "6", "--tilt-duration", "0.05", "--max-transient", "0.05",
     "--measure", "0.1", "--dt", "1e-5", "--sample-every", "0.005", "--dump-every", "0.005", "--no-plots", "--quiet",
     "--out", inc])
run([a.analyse, "--theta", "24", "--density", "2500", "--no-plots", "--quiet", "--out", ana, os.path.join(inc, "dump.lammpstrj")])
summaries = {name: json.load(open(os.path.join(d, "summary.json"))) for name, d in (("incline", inc), ("analyse", ana))}
# a run stopped by a fault (grains so soft that the tilted flow overlaps them beyond the limit):
# exit status 3, and its partial summary names the fault
fault_dir = os.path.join(a.work, "fault")
p = subprocess.run([a.incline, "--E", "30000", "--H", "6", "--lx", "6", "--ly", "6", "--theta", "40", "--tilt-duration",
                    "0.05", "--max-transient", "2", "--measure", "0.2", "--no-plots", "--quiet", "--out", fault_dir],
                   capture_output=True, text=True)
check(p.returncode == 3, "a fault exits with status 3 (%d)" % p.returncode)
faulted = json.load(open(os.path.join(fault_dir, "summary.json")))
e = errors(faulted)
check(not e, "the summary written at a fault validates%s" % ("" if not e else ": " + e[0]))
check(isinstance(faulted["protocol"]["fault"], str) and "overlap" in faulted["protocol"]["fault"] and
      faulted["protocol"]["interrupted"] is True, "it names the fault and says the run is partial")
check(summaries["incline"]["protocol"]["fault"] is None, "a run without a fault has fault null")
check(os.path.getsize(os.path.join(fault_dir, "timeseries.csv")) > 100, "the time series up to the fault is written")
# softer still: the fault comes while the layer is prepared, before the protocol runs; still 3
p = subprocess.run([a.incline, "--E", "3000", "--H", "6", "--lx", "6", "--ly", "6", "--no-plots", "--quiet", "--out",
                    os.path.join(a.work, "fault_early")], capture_output=True, text=True)
check(p.returncode == 3 and "run stopped while the layer was prepared" in p.stderr and "overlap" in p.stderr and
      sorted(os.listdir(os.path.join(a.work, "fault_early"))) == [".rheodem.lock", "config.toml"],
      "a fault while the layer is prepared exits with status 3 and writes no outputs (%d: %s; %s)" %
      (p.returncode, p.stderr.strip()[-120:], sorted(os.listdir(os.path.join(a.work, "fault_early")))))

for name, s in summaries.items():
    e = errors(s)
    check(not e, "%s summary validates%s" % (name, "" if not e else ": " + e[0]))
    check(s.get("schema_version") == 1 and type(s["schema_version"]) is int, name + " schema_version is the integer 1")

pr = summaries["incline"]["protocol"]
check(pr["state"] != "steady" and pr["steady_since_s"] is None,
      "a flow not steady (state %s) has steady_since_s null, not %r" % (pr["state"], pr["steady_since_s"]))
res = summaries["analyse"]["results"]
check(res["mu_bulk"] is None and isinstance(res.get("mu_bulk_reason"), str),
      "analyse without contacts: mu_bulk null with its reason")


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


mutations = [
    ("key missing", ["results", "phi_bulk"], drop),
    ("schema_version missing", ["schema_version"], drop),
    ("schema_version as a string", ["schema_version"], setter("1")),
    ("number as a string", ["results", "H_d"], setter("6.1")),
    ("null where none is allowed", ["results", "tan_theta"], setter(None)),
    ("sentinel -1 for an error bar", ["results", "phi_bulk_error"], setter(-1)),
    ("boolean as a number", ["results", "bagnold", "ok"], setter(1)),
    ("unknown key", ["results", "phi_bulk_typo"], setter(0.5)),
]
for name, s in summaries.items():
    for what, path, change in mutations:
        check(bool(errors(broken(s, path, change))), "%s summary with %s (%s) is refused" % (name, what, ".".join(path)))
check(bool(errors(broken(summaries["incline"], ["protocol", "steady_since_s"], setter(-1)))),
      "incline summary with steady_since_s -1 is refused")
legacy = json.load(open(a.legacy))
check(bool(errors(legacy)), "a summary of the layout before schema_version is refused")

if failures:
    sys.exit("%d check(s) failed" % len(failures))
