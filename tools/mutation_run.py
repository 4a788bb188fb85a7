#!/usr/bin/env python3
"""Mutation run: feeds the celestim command thousands of broken input files, one kind at a time,
and tabulates how each run ended. Meant for a build with sanitizers
(-DCELESTIM_SANITIZE="address;undefined", or the fuzz build of scripts/dev fuzz).

    tools/mutation_run.py CELESTIM_BINARY WORK_DIR [--cases N] [--jobs J] [--seed S]

Every case writes its inputs to WORK_DIR/<kind>/<n>/, runs one command there and is classified:
  ok          exit 0
  refused     exit 2 (bad input) whose message names the mutated file
  other file  exit 2 whose message names another input of the case (e.g. a mesh too large for
              the geometry: the geometry file's camera is inside the body)
  unnamed     exit 2 whose message names no input file
  device      another documented exit code (3 … 6)
  internal    exit 1: an error the command did not expect (a defect)
  crash       a signal, or a sanitizer report on stderr (a defect)
  timeout     still running after --timeout seconds (a defect)
A Markdown table goes to stdout and WORK_DIR/mutation_table.md; each defect's inputs and stderr
stay in its folder (the others are removed). Exit status 1 when there is any defect."""
import argparse
import concurrent.futures
import json
import os
import random
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests" / "fuzz"))
import make_corpus  # noqa: E402  (the fuzzers' seeds: meshes, mission frames)

SCENE = {
    "camera": {"fov_deg": 20.0, "resolution_px": [64, 64]},
    "image": {"bit_depth": 16, "radiance_full_scale_W_m2_sr": 100.0},
    "outputs": {"image_png": True, "labels": ["mask_lit", "depth_range", "l1"]},
    "render": {"samples_per_pixel": 1, "shadows": True},
    "sun": {"irradiance_W_m2": 1361.0},
}
GEOMETRY = {"samples": [{"bodies": [{"orientation": [1, 0, 0, 0], "position_m": [0, 0, 0]}],
                         "camera": {"orientation": [0.7071067811865476, -0.7071067811865475, 0, 0],
                                    "position_m": [0, -3000, 0]},
                         "sun": {"direction": [-0.6, -0.55, 0.58]}}]}
BODY = {"name": "rock", "material": {"model": "lambert", "albedo": 0.15},
        "shape": {"sphere": {"radius_m": 500.0}}}
NOISE = {"seed": 1, "gaussian_blur": {"sigma_px": 1.0},
         "generic_noise": {"type": "gaussian", "mean": 0.01, "variance": 1e-4},
         "dead_pixels": {"count": 5, "value": 0}, "gamma": {"gamma": 1.2}}
DATASET = {"samples": 2, "seed": 3,
           "scene": {"camera": {"resolution_px": [48, 48], "fov_deg": 12},
                     "image": {"bit_depth": 8, "radiance_full_scale_W_m2_sr": 300}},
           "body": {"name": "rock", "shape": {"sphere": {"radius_m": 500}},
                    "material": {"model": "lambert", "albedo": 0.1}},
           "viewpoint": {"range_m": {"dist": "uniform", "min": 5000, "max": 9000},
                         "direction": {"mode": "sphere"},
                         "sun": {"phase_deg": {"dist": "uniform", "min": 0, "max": 120}}},
           "labels": ["mask_lit", "l1"]}

SPECIAL_VALUES = ["1e400", "-1e400", "1" + "0" * 400, "-1", "0", "1e-320", "NaN", "null", "true",
                  '""', '"' + "x" * 100000 + '"', "[]", "{}", "[" * 100000 + "]" * 100000,
                  '"\udcff"', "4294967296", "-2147483649", '"../../../etc/passwd"', "0.5"]


def png_bytes(width=64, height=64):
    """A tiny 8-bit grey PNG, written without a library (stored deflate blocks)."""
    import struct
    import zlib
    raw = b"".join(b"\0" + bytes((x * 4 + y) % 256 for x in range(width)) for y in range(height))
    chunk = lambda kind, data: (struct.pack(">I", len(data)) + kind + data +
                                struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def transfer_spk():
    """A one-segment SPK (type 2, one record: body 5 about the barycentre) in transfer format."""
    record = [0.0, 100.0, 10.0, 1.0, 0.5, 20.0, -1.0, 0.25, 30.0, 2.0, 0.125]
    data = record + [-100.0, 200.0, float(len(record)), 1.0]
    lines = ["DAFETF NAIF DAF ENCODED TRANSFER FILE", "'DAF/SPK '", "'2'", "'6'",
             "'" + "celestim mutation seed".ljust(60) + "'", f"BEGIN_ARRAY 1 {len(data)}",
             "'" + "seed".ljust(40) + "'", f"'{make_corpus.transfer_number(-100.0)}'", f"'{make_corpus.transfer_number(100.0)}'",
             "'5'", "'0'", "'1'", "'2'", str(len(data))]
    lines += [f"'{make_corpus.transfer_number(v)}'" for v in data]
    lines += [f"END_ARRAY 1 {len(data)}", "TOTAL_ARRAYS 1", " ~NAIF/SPC BEGIN COMMENTS~",
              " ~NAIF/SPC END COMMENTS~"]
    return ("\n".join(lines) + "\n").encode()


LSK = b"""KPL/LSK
\\begindata
DELTET/DELTA_T_A = 32.184
DELTET/K = 1.657D-3
DELTET/EB = 1.671D-2
DELTET/M = ( 6.239996D0 1.99096871D-7 )
DELTET/DELTA_AT = ( 10, @1972-JAN-1 36, @2015-JUL-1 37, @2017-JAN-1 )
NAIF_BODY_NAME += ( 'SEED BODY' )
NAIF_BODY_CODE += ( 5 )
\\begintext
"""


def dump(value):
    return json.dumps(value, indent=1).encode()


# kind → (files of the case, the mutated file's name, the command's arguments)
def render_case(mutated):
    files = {"scene.json": dump(SCENE), "geometry.json": dump(GEOMETRY), "body.json": dump(BODY)}
    return files, mutated, ["render", "--scene", "scene.json", "--geometry", "geometry.json",
                            "--body", "body.json", "-o", "out"]


def mesh_case(extension, data):
    body = dict(BODY, shape={"file": "shape" + extension})
    files = {"scene.json": dump(SCENE), "geometry.json": dump(GEOMETRY), "body.json": dump(body),
             "shape" + extension: data}
    return files, "shape" + extension, ["render", "--scene", "scene.json", "--geometry",
                                        "geometry.json", "--body", "body.json", "-o", "out"]


def kinds():
    meshes = make_corpus.mesh()
    frames = make_corpus.mission_image()
    corto_scene = make_corpus.CORTO_SCENE
    corto_geometry = make_corpus.CORTO_GEOMETRY
    table = {
        "scene JSON": lambda: render_case("scene.json"),
        "geometry JSON": lambda: render_case("geometry.json"),
        "body JSON": lambda: render_case("body.json"),
        "CORTO scene": lambda: ({"scene.json": dump(corto_scene), "geometry.json": dump(corto_geometry),
                                 "body.json": dump(BODY)}, "scene.json",
                                ["render", "--scene", "scene.json", "--geometry", "geometry.json",
                                 "--body", "body.json", "--corto-unit-m", "100", "-o", "out"]),
        "CORTO geometry": lambda: ({"scene.json": dump(corto_scene),
                                    "geometry.json": dump(corto_geometry), "body.json": dump(BODY)},
                                   "geometry.json",
                                   ["render", "--scene", "scene.json", "--geometry", "geometry.json",
                                    "--body", "body.json", "--corto-unit-m", "100", "-o", "out"]),
        "OBJ mesh": lambda: mesh_case(".obj", meshes["0-icosahedron.obj"][1:]),
        "PLY mesh (ASCII)": lambda: mesh_case(".ply", meshes["1-ascii.ply"][1:]),
        "PLY mesh (binary)": lambda: mesh_case(".ply", meshes["1-binary.ply"][1:]),
        "ICQ mesh": lambda: mesh_case(".icq", meshes["2-cube.icq"][1:]),
        "noise JSON": lambda: ({"in.png": png_bytes(), "noise.json": dump(NOISE)}, "noise.json",
                               ["noise", "in.png", "-c", "noise.json", "-o", "out"]),
        "PNG image": lambda: ({"in.png": png_bytes(), "noise.json": dump(NOISE)}, "in.png",
                              ["noise", "in.png", "-c", "noise.json", "-o", "out"]),
        "dataset JSON": lambda: ({"dataset.json": dump(DATASET)}, "dataset.json",
                                 ["dataset", "generate", "dataset.json", "-o", "out"]),
        "ISIS3 cube": lambda: ({"frame.cub": frames["0-isis.cub"][1:]}, "frame.cub",
                               ["mission", "import", "frame.cub", "-o", "out"]),
        "PDS3 image": lambda: ({"frame.img": frames["1-pds3.img"][1:]}, "frame.img",
                               ["mission", "import", "frame.img", "-o", "out"]),
        "FITS image": lambda: ({"frame.fits": frames["3-navcam.fits"][1:]}, "frame.fits",
                               ["mission", "import", "frame.fits", "-o", "out"]),
        "SPICE SPK (transfer)": lambda: ({"seed.xsp": transfer_spk(), "seed.tls": LSK}, "seed.xsp",
                                         ["spice", "state", "-k", "seed.tls", "-k", "seed.xsp",
                                          "--target", "5", "--observer", "0", "-t", "ET 10"]),
        "SPICE text kernel": lambda: ({"seed.xsp": transfer_spk(), "seed.tls": LSK}, "seed.tls",
                                      ["spice", "state", "-k", "seed.tls", "-k", "seed.xsp",
                                       "--target", "SEED BODY", "--observer", "0",
                                       "-t", "2000-01-01T12:00:10"]),
    }
    return table


def mutate_json(data, rng):
    """Replaces one value, key or piece of text of a JSON file with something hostile."""
    text = data.decode("utf-8", "surrogateescape")
    choice = rng.random()
    if choice < 0.5:
        # A value after a colon or in an array, replaced by a special one.
        spots = [i for i, c in enumerate(text) if c in ":[,"]
        at = rng.choice(spots) + 1
        end = at
        depth = 0
        while end < len(text):
            c = text[end]
            if c in "[{":
                depth += 1
            elif c in "]}":
                if depth == 0:
                    break
                depth -= 1
            elif c == "," and depth == 0:
                break
            end += 1
        text = text[:at] + " " + rng.choice(SPECIAL_VALUES) + text[end:]
    elif choice < 0.65:
        # A key repeated with another value (duplicate keys).
        brace = rng.choice([i for i, c in enumerate(text) if c == "{"])
        text = text[:brace + 1] + ' "seed": 1, "seed": 2, ' + text[brace + 1:] \
            if rng.random() < 0.3 else _duplicate_first_key(text, brace)
    elif choice < 0.8:
        # A key renamed (unknown field) or removed with its value.
        keys = [i for i in range(len(text)) if text[i] == '"' and text.find('":', i + 1) != -1]
        if keys:
            at = rng.choice(keys)
            text = text[:at + 1] + "x" + text[at + 1:]
    else:
        return mutate_bytes(data, rng)
    return text.encode("utf-8", "surrogateescape")


def _duplicate_first_key(text, brace):
    end = text.find(",", brace)
    close = text.find("}", brace)
    if end == -1 or (close != -1 and close < end):
        return text
    member = text[brace + 1:end]
    return text[:brace + 1] + member + "," + member + text[end:]


def mutate_bytes(data, rng):
    """Flips, inserts, deletes or duplicates bytes, or truncates the file."""
    data = bytearray(data)
    for _ in range(1 + rng.randrange(8)):
        if not data:
            data.append(rng.randrange(256))
        at = rng.randrange(len(data))
        op = rng.randrange(6)
        if op == 0:
            data[at] = rng.randrange(256)
        elif op == 1:
            data.insert(at, rng.choice([0, 0xff, ord("9"), ord("-"), ord("\n"), rng.randrange(256)]))
        elif op == 2:
            del data[at]
        elif op == 3:
            del data[at:]
        elif op == 4:
            data[at:at] = data[at:at + rng.randrange(1, 64)] * rng.randrange(1, 50)
        else:
            digits = str(rng.choice([2 ** 31, 2 ** 32, 2 ** 63, 10 ** 30, -1, 0])).encode()
            data[at:at] = digits
    return bytes(data)


def mutate_text_numbers(data, rng):
    """Replaces a number in a text file (OBJ, PLY, ICQ, PVL) with a hostile one."""
    import re
    text = data.decode("latin-1")
    numbers = list(re.finditer(r"-?\d+(\.\d+)?", text))
    if not numbers:
        return mutate_bytes(data, rng)
    m = rng.choice(numbers)
    value = rng.choice(["1.5", "-1", "0", "2147483648", "4294967296", "1e400", "nan", "-99999999",
                        "1" + "0" * 40, "0x10"])
    return (text[:m.start()] + value + text[m.end():]).encode("latin-1")


def mutate(kind, data, rng):
    if kind == "SPICE SPK (transfer)" and rng.random() < 0.5:
        return mutate_text_numbers(data, rng)
    if kind.endswith("JSON") or kind.startswith("CORTO"):
        return mutate_json(data, rng)
    if kind in ("PNG image", "PLY mesh (binary)", "FITS image") or rng.random() < 0.4:
        return mutate_bytes(data, rng)
    return mutate_text_numbers(data, rng)


SANITIZER_MARKS = ("ERROR: AddressSanitizer", "ERROR: LeakSanitizer", "runtime error:",
                   "UndefinedBehaviorSanitizer")


def run_case(binary, work, kind, index, seed, timeout_s):
    rng = random.Random(f"{seed}/{kind}/{index}")
    files, mutated, args = kinds()[kind]()
    files[mutated] = mutate(kind, files[mutated], rng)
    folder = work / kind.replace(" ", "_").replace("(", "").replace(")", "") / str(index)
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True)
    for name, data in files.items():
        (folder / name).write_bytes(data)
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:exitcode=99",
               UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:exitcode=98")
    try:
        proc = subprocess.run([binary] + args, cwd=folder, capture_output=True, timeout=timeout_s,
                              env=env)
        code, stderr = proc.returncode, proc.stderr.decode("utf-8", "replace")
    except subprocess.TimeoutExpired:
        code, stderr = None, "timeout"
    if code is None:
        outcome = "timeout"
    elif code < 0 or code in (98, 99) or any(mark in stderr for mark in SANITIZER_MARKS):
        outcome = "crash"
    elif code == 0:
        outcome = "ok"
    elif code == 1:
        outcome = "internal"
    elif code == 2:
        if mutated in stderr:
            outcome = "refused"
        elif any(name in stderr for name in files):
            outcome = "other file"
        else:
            outcome = "unnamed"
    else:
        outcome = "device"
    (folder / "stderr.txt").write_text(stderr[-20000:])
    if outcome in ("ok", "refused", "other file", "device"):
        shutil.rmtree(folder)
    return kind, outcome, stderr.strip().splitlines()[-1][:160] if stderr.strip() else ""


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("binary")
    parser.add_argument("work")
    parser.add_argument("--cases", type=int, default=250, help="cases per input kind")
    parser.add_argument("--jobs", type=int, default=os.cpu_count())
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--timeout", type=float, default=120)
    parser.add_argument("--kinds", default="", help="comma-separated subset of the kinds")
    options = parser.parse_args()
    work = Path(options.work).resolve()
    work.mkdir(parents=True, exist_ok=True)
    names = [k for k in kinds() if not options.kinds or k in options.kinds.split(",")]
    outcomes = ["ok", "refused", "other file", "unnamed", "device", "internal", "crash", "timeout"]
    counts = {k: dict.fromkeys(outcomes, 0) for k in names}
    examples = {}
    done = 0
    total = len(names) * options.cases
    with concurrent.futures.ThreadPoolExecutor(options.jobs) as pool:
        futures = [pool.submit(run_case, os.path.abspath(options.binary), work, kind, i,
                               options.seed, options.timeout)
                   for kind in names for i in range(options.cases)]
        for future in concurrent.futures.as_completed(futures):
            kind, outcome, last_line = future.result()
            counts[kind][outcome] += 1
            if outcome not in ("ok", "refused", "other file", "device"):
                examples.setdefault((kind, outcome), last_line)
            done += 1
            if done % 100 == 0 or done == total:
                print(f"mutation run: {done}/{total}", file=sys.stderr, flush=True)
    lines = ["| input kind | cases | exit 0 | exit 2, names the file | exit 2, names another input "
             "| exit 2, names none | device exit | exit 1 | crash / sanitizer | timeout |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for kind in names + ["all"]:
        row = ({o: sum(counts[k][o] for k in names) for o in outcomes} if kind == "all"
               else counts[kind])
        lines.append(f"| {kind} | {sum(row.values())} | " + " | ".join(str(row[o]) for o in outcomes)
                     + " |")
    table = "\n".join(lines)
    print(table)
    for (kind, outcome), line in sorted(examples.items()):
        print(f"- {kind}, {outcome}: {line}")
    (work / "mutation_table.md").write_text(table + "\n")
    defects = sum(counts[k][o] for k in names for o in ("internal", "crash", "timeout", "unnamed"))
    sys.exit(1 if defects else 0)


if __name__ == "__main__":
    main()
