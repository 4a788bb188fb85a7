#!/usr/bin/env python3
"""Writes the fuzzers' seed corpus: one folder per fuzzer under OUT, each seed a small valid input
of one kind (its first byte, '0', '1', …, picks the reader, as in tests/fuzz/fuzz_support.h).

    make_corpus.py OUT

Seeds are made here rather than kept as binary files, so that each says what it is."""
import json
import math
import struct
import sys
from pathlib import Path

SCENE = {
    "camera": {"fov_deg": 28.0, "principal_point_px": [32.0, 32.0], "resolution_px": [64, 64]},
    "image": {"bit_depth": 16, "radiance_full_scale_W_m2_sr": 86.6},
    "outputs": {"image_png": True, "labels": ["depth_range", "normal_camera", "l1"], "radiance_tiff": False},
    "render": {"samples_per_pixel": 1, "shadows": True, "pixel_filter": "box",
               "min_resolved_diameter_px": 2.0},
    "sun": {"extended_disk": False, "irradiance_W_m2": 1361.0},
}
POSE = {"orientation": [0.7071067811865476, -0.7071067811865475, 0.0, 0.0],
        "position_m": [0.0, -3000.0, 0.0]}
GEOMETRY = {"samples": [{"bodies": [{"orientation": [1, 0, 0, 0], "position_m": [0, 0, 0]}],
                         "camera": POSE, "sun": {"direction": [-0.6, -0.55, 0.58]}}]}
BODIES = [
    {"name": "sphere", "material": {"albedo": 0.15, "model": "lambert"},
     "shape": {"sphere": {"radius_m": 500.0}}},
    {"name": "rock", "material": {"model": "hapke", "albedo": 0.2},
     "shape": {"file": "rock.obj"}, "pass_index": 3},
    {"name": "ell", "material": {"model": "lommel_seeliger", "albedo": 0.1},
     "shape": {"model": {"base": {"ellipsoid": {"semi_axes_m": [500.0, 425.0, 350.0]}},
                         "craters": {"count": 3, "min_diameter_m": 15.0, "max_diameter_m": 50.0}}}},
]
CORTO_SCENE = {"camera_settings": {"fov": 20.0, "res_x": 64, "res_y": 64, "film_exposure": 1.0,
                                   "bit_encoding": "16", "viewtransform": "Standard", "K": [
                                       [100, 0, 32], [0, 100, 32], [0, 0, 1]]},
               "sun_settings": {"angle": 0.00927, "energy": 2.0},
               "body_settings": {"pass_index": 1, "diffuse_bounces": 0},
               "rendering_settings": {"engine": "CYCLES", "device": "CPU", "samples": 4}}
CORTO_GEOMETRY = {"sun": {"position": [[0, 10, 10]]},
                  "camera": {"position": [[0, -12, 0]], "orientation": [[0.7071, 0.7071, 0, 0]]},
                  "body": {"position": [[0, 0, 0]], "orientation": [[1, 0, 0, 0]]}}
INTRINSICS = {"fx_px": 100.0, "fy_px": 100.0, "cx_px": 32.0, "cy_px": 32.0, "width_px": 64,
              "height_px": 64, "distortion": {"k1": -0.08, "k2": 0.01}}


def config_json():
    kinds = [SCENE, GEOMETRY] + [None] + [CORTO_SCENE, CORTO_GEOMETRY, POSE, INTRINSICS]
    seeds = {}
    for which, value in enumerate(kinds):
        if value is not None:
            seeds[f"{which}-kind.json"] = str(which) + json.dumps(value, indent=1)
    for i, body in enumerate(BODIES):
        seeds[f"2-body-{i}.json"] = "2" + json.dumps(body, indent=1)
    seeds["0-nan.json"] = "0" + json.dumps(SCENE).replace("28.0", "NaN")
    return {name: text.encode() for name, text in seeds.items()}


def icosahedron():
    t = (1 + math.sqrt(5)) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t),
         (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9),
         (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    return v, f


def mesh():
    v, f = icosahedron()
    obj = "# icosahedron\n" + "".join(f"v {x} {y} {z}\n" for x, y, z in v)
    obj += "vn 0 0 1\nvt 0.5 0.5\n" + "".join(f"f {a+1} {b+1} {c+1}\n" for a, b, c in f)
    header = (f"ply\nformat {{}} 1.0\ncomment icosahedron\nelement vertex {len(v)}\n"
              "property float x\nproperty float y\nproperty float z\n"
              f"element face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n")
    ply_ascii = header.format("ascii") + "".join(f"{x} {y} {z}\n" for x, y, z in v) + "".join(
        f"3 {a} {b} {c}\n" for a, b, c in f)
    ply_binary = header.format("binary_little_endian").encode()
    ply_binary += b"".join(struct.pack("<3f", *p) for p in v)
    ply_binary += b"".join(struct.pack("<B3i", 3, *t) for t in f)
    # ICQ: q, then the six faces' (q+1)² vectors of a cube projected on a sphere.
    q = 2
    icq = f"{q}\n"
    for face in range(6):
        for j in range(q + 1):
            for i in range(q + 1):
                a, b = 2 * i / q - 1, 2 * j / q - 1
                p = [(1, a, b), (-1, a, b), (a, 1, b), (a, -1, b), (a, b, 1), (a, b, -1)][face]
                n = math.sqrt(sum(c * c for c in p))
                icq += " ".join(f"{c / n:.6f}" for c in p) + "\n"
    return {"0-icosahedron.obj": ("0" + obj).encode(), "1-ascii.ply": ("1" + ply_ascii).encode(),
            "1-binary.ply": b"1" + ply_binary, "2-cube.icq": ("2" + icq).encode()}


ISIS_LABEL = (
    "Object = IsisCube\n  Object = Core\n    StartByte = 1025\n    Format = BandSequential\n"
    "    Group = Dimensions\n      Samples = 4\n      Lines = 3\n      Bands = 1\n"
    "    End_Group\n    Group = Pixels\n      Type = SignedWord\n      ByteOrder = Lsb\n"
    "      Base = 100.0\n      Multiplier = 0.5\n    End_Group\n  End_Object\n"
    "  Group = Instrument\n    SpacecraftName = OSIRIS-REX\n    InstrumentId = NavCam\n"
    "    TargetName = Bennu\n    StartTime = 2020-03-03T21:30:31.138\n"
    "    ExposureDuration = 4.3 <ms>\n  End_Group\n"
    "End_Object\nObject = Table\n  Name = Track\n  StartByte = 1049\n  Bytes = 48\n"
    "  Records = 2\n  ByteOrder = Lsb\n  Group = Field\n    Name = X\n    Type = Double\n"
    "    Size = 2\n  End_Group\n  Group = Field\n    Name = ET\n    Type = Double\n"
    "    Size = 1\n  End_Group\nEnd_Object\nEnd\n")


def pvl():
    return {"isis.lbl": ISIS_LABEL.encode(),
            "pds3.lbl": PDS3_LABEL.encode(),
            "nested.lbl": b"Object = A\n Group = B\n  K = (1, 2, \"three\") <m>\n  L = {a, b}\n"
                          b" End_Group\nEnd_Object\nEnd\n"}


PDS3_LABEL = (
    "PDS_VERSION_ID = PDS3\r\nRECORD_TYPE = FIXED_LENGTH\r\nRECORD_BYTES = 8\r\n^IMAGE = 65\r\n"
    "SPACECRAFT_NAME = \"DAWN\"\r\nINSTRUMENT_ID = \"FC2\"\r\nTARGET_NAME = \"VESTA\"\r\n"
    "START_TIME = 2011-08-01T12:00:00.000\r\nEXPOSURE_DURATION = 250 <ms>\r\nOBJECT = IMAGE\r\n"
    "  LINES = 3\r\n  LINE_SAMPLES = 4\r\n  SAMPLE_TYPE = MSB_UNSIGNED_INTEGER\r\n"
    "  SAMPLE_BITS = 16\r\n  SCALING_FACTOR = 2.0\r\n  OFFSET = 1.0\r\nEND_OBJECT = IMAGE\r\nEND\r\n")


def fits():
    cards = ["SIMPLE  =                    T", "BITPIX  =                   16",
             "NAXIS   =                    2", "NAXIS1  =                    5",
             "NAXIS2  =                    2", "BZERO   =                32768",
             "DATE-OBS= '2020-03-03T21:30:31.138'", "EXPTIME =               0.0043",
             "BUNIT   = 'DN      '", "INSTRUME= 'NAVCAM  '", "END"]
    header = "".join(card.ljust(80) for card in cards).ljust(2880).encode()
    pixels = b"".join(struct.pack(">h", v - 32768) for v in [0, 1, 2, 3, 60000, 5, 6, 7, 8, 65535])
    return header + pixels.ljust(2880, b"\0")


def mission_image():
    cube = ISIS_LABEL.encode().ljust(1024, b"\0")
    cube += struct.pack("<12h", 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, -32768)
    cube += struct.pack("<6d", 1.5, -2.5, 10.0, 3.5, 4.5, 20.0)
    pds3 = PDS3_LABEL.encode().ljust(512, b"\0") + struct.pack(">12H", *range(11), 4095)
    pds4 = ("<?xml version=\"1.0\"?>\n<Product_Observational><Observation_Area><Time_Coordinates>"
            "<start_date_time>2019-02-21T22:48:00Z</start_date_time></Time_Coordinates>"
            "</Observation_Area><File_Area_Observational><File><file_name>x.img</file_name></File>"
            "<Array_2D_Image><offset unit=\"byte\">0</offset><Axis_Array><elements>4</elements>"
            "</Axis_Array></Array_2D_Image></File_Area_Observational></Product_Observational>\n")
    # A header cfitsio opens but finds no image in (NUL inside NAXIS): it once leaked the handle.
    no_image = fits().replace(b"NAXIS   =                    2", b"NAXIS   =                   \x002", 1)
    return {"0-isis.cub": b"0" + cube, "1-pds3.img": b"1" + pds3, "2-pds4.xml": b"2" + pds4.encode(),
            "3-navcam.fits": b"3" + fits(), "3-no-image.fits": b"3" + no_image}


def request_frame(payload, request_type=1, request_id=3):
    body = json.dumps(payload).encode()
    return b"CELQ" + struct.pack("<HHII", 1, request_type, request_id, len(body)) + body


def protocol():
    request = {"camera": POSE, "bodies": [{"orientation": [1, 0, 0, 0], "position_m": [0, 0, 0]}],
               "sun": {"direction": [-0.6, -0.55, 0.58]},
               "options": {"bit_depth": 16, "encoding": "png", "labels": True, "timings": False}}
    corto = struct.pack(">17d", 0, 10, 10, 0, -12, 0, 0.7071, 0.7071, 0, 0, 0, 0, 0, 1, 0, 0, 0)
    reply_json = json.dumps({"status": "ok", "width": 2, "height": 2, "bit_depth": 8,
                             "encoding": "raw", "labels": {"bodies": []}}).encode()
    image = bytes([0, 64, 128, 255])
    reply = b"CELR" + struct.pack("<HHIIQ", 1, 0, 7, len(reply_json), len(image))
    error_json = json.dumps({"status": "malformed",
                             "error": {"code": 1, "message": "/camera: not an object"}}).encode()
    error = b"CELR" + struct.pack("<HHIIQ", 1, 1, 7, len(error_json), 0)
    return {"0-render.bin": b"0" + request_frame(request),
            "0-two-bodies.bin": b"0" + request_frame(
                dict(request, bodies=request["bodies"] * 2), request_id=4),
            "1-corto.bin": b"1" + corto,
            "2-reply.bin": b"2" + reply + reply_json + image,
            "2-error.bin": b"2" + error + error_json}


LSK_AND_SCLK = """KPL/LSK
\\begindata
DELTET/DELTA_T_A = 32.184
DELTET/K = 1.657D-3
DELTET/EB = 1.671D-2
DELTET/M = ( 6.239996D0 1.99096871D-7 )
DELTET/DELTA_AT = ( 10, @1972-JAN-1 36, @2015-JUL-1 37, @2017-JAN-1 )
SCLK_KERNEL_ID = ( @2018-09-28/01:15:03.00 )
SCLK_DATA_TYPE_5 = ( 1 )
SCLK01_TIME_SYSTEM_5 = ( 2 )
SCLK01_N_FIELDS_5 = ( 2 )
SCLK01_MODULI_5 = ( 4294967296 256 )
SCLK01_OFFSETS_5 = ( 0 0 )
SCLK_PARTITION_START_5 = ( 0.0 )
SCLK_PARTITION_END_5 = ( 1.0995116277750E+12 )
SCLK01_COEFFICIENTS_5 = ( 0.0 -6.3E+08 1.0 1.0E+11 -2.4E+08 1.0000001 )
FRAME_SEED+Y = -5001
TEXT += 'it''s'
\\begintext
"""


def transfer_number(x):
    """A number as the SPICE transfer format writes it: hexadecimal mantissa ^ exponent."""
    if x == 0:
        return "0^0"
    sign = "-" if x < 0 else ""
    _, e = math.frexp(abs(x))
    e16 = -((-e) // 4)
    digits = format(int(round(abs(x) / 16.0 ** e16 * 16 ** 14)), "X").rjust(14, "0").rstrip("0") or "0"
    return f"{sign}{digits}^{'-' if e16 < 0 else ''}{format(abs(e16), 'X')}"


def transfer_daf(kind, ints, start, stop, data, nd=2, ni=6):
    lines = ["DAFETF NAIF DAF ENCODED TRANSFER FILE", f"'DAF/{kind.ljust(4)}'", f"'{nd}'", f"'{ni}'",
             "'" + "seed".ljust(60) + "'", f"BEGIN_ARRAY 1 {len(data)}", "'" + "seed".ljust(40) + "'",
             f"'{transfer_number(start)}'", f"'{transfer_number(stop)}'"]
    lines += [f"'{format(v, 'X') if v >= 0 else '-' + format(-v, 'X')}'" for v in ints]
    lines += [str(len(data))] + [f"'{transfer_number(v)}'" for v in data]
    lines += [f"END_ARRAY 1 {len(data)}", "TOTAL_ARRAYS 1"]
    return ("\n".join(lines) + "\n").encode()


def spice():
    chebyshev = [0.0, 100.0, 10.0, 1.0, 0.5, 20.0, -1.0, 0.25, 30.0, 2.0, 0.125, -100.0, 200.0, 11.0, 1.0]
    # Type 13: three states (Hermite window of 2) at -10, 0, 10 s.
    states = [1, 2, 3, 0.1, 0.2, 0.3, 2, 4, 6, 0.1, 0.2, 0.3, 3, 6, 9, 0.1, 0.2, 0.3]
    hermite = states + [-10.0, 0.0, 10.0] + [1.0, 3.0]
    # CK type 3: two quaternions (with rates) in one interpolation interval.
    ck = [1, 0, 0, 0, 0, 0, 0, 0.9238795325112867, 0, 0, 0.3826834323650898, 0, 0, 0.001]
    ck += [1000.0, 2000.0] + [1000.0] + [1.0, 2.0]
    return {"0-lsk-sclk.tk": ("0" + LSK_AND_SCLK).encode(),
            "1-spk2.xsp": b"1" + transfer_daf("SPK", [5, 0, 1, 2], -100.0, 100.0, chebyshev),
            "1-spk13.xsp": b"1" + transfer_daf("SPK", [-5, 5, 1, 13], -10.0, 10.0, hermite),
            "1-ck3.xc": b"1" + transfer_daf("CK", [-5000, 1, 3, 1], 1000.0, 2000.0, ck)}


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = Path(sys.argv[1])
    corpora = {"config_json_fuzzer": config_json(), "mesh_fuzzer": mesh(),
               "pvl_fuzzer": pvl(), "mission_image_fuzzer": mission_image(),
               "protocol_fuzzer": protocol(), "spice_fuzzer": spice()}
    for fuzzer, seeds in corpora.items():
        folder = out / fuzzer
        folder.mkdir(parents=True, exist_ok=True)
        for name, data in seeds.items():
            (folder / name).write_bytes(data)
    print(f"seed corpus: {sum(map(len, corpora.values()))} seeds in {out}")


if __name__ == "__main__":
    main()
