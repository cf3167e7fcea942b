#!/usr/bin/env python3
"""Generate the golden frames of the ADCS protocol.

Writes ``tests/golden/golden_frames.c`` (the C test vectors declared in
``tests/golden/golden_frames.h``) and ``tests/golden/frames.txt`` (the same
frames, one per line, for tools in other languages).

The frames are encoded by ``tools/adcs_protocol.py``, an implementation
independent of the generated C codec. Its COBS and CRC-32C are cross-checked,
frame by frame, against the PyPI packages ``cobs`` and ``crc32c`` (pinned in
``tools/requirements-tools.txt``); the script refuses to write anything if
the packages are missing or disagree. ``make golden`` creates a venv with
them; by hand::

    python3 -m venv .venv-tools
    .venv-tools/bin/pip install -r tools/requirements-tools.txt
    .venv-tools/bin/python tools/golden_frames.py

``--check`` compares instead of writing, and exits 1 if the files are stale.
"""

from __future__ import annotations

import argparse
import math
import random
import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
import adcs_protocol as ap  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
DEFAULT_C = REPO / "tests" / "golden" / "golden_frames.c"
DEFAULT_TXT = REPO / "tests" / "golden" / "frames.txt"
REQUIREMENTS = "tools/requirements-tools.txt"

#: The NaN gcc's NAN macro produces on x86-64 (and ARM): quiet, positive,
#: no payload.
NAN_BITS = 0x7FC00000
NAN = ap.f32_from_bits(NAN_BITS)

#: 2027-01-01T00:00:00Z in microseconds since the POSIX epoch, plus a tail
#: that uses every byte of the u64.
T0 = 1798761600123456

# --------------------------------------------------------------------------
# The cases. Enums are given by value name, flags as lists of bit names, so
# that the C fill functions use the generated constants. Arrays with a
# `count` are given in full (the rows past the count are zero, which is what
# a decoder leaves in the struct); only `count` rows go on the wire. Every
# float is exactly representable in binary32 (checked below).

CASES: list[tuple[str, str, int, dict[str, Any]]] = [
    ("heartbeat", "heartbeat", 0x0000, {
        "t_us": T0,
        "node": "FIRMWARE",
        "uptime_s": 0x12345678,
    }),
    ("version", "version", 0x0001, {
        "node": "HOST_SIM",
        "protocol_version": 1,
        "schema_hash": None,  # filled with the schema hash below
        "sw_major": 1,
        "sw_minor": 12,
        "sw_patch": 255,
        "build_id": 0x9ABCDEF0,
    }),
    ("sensor_packet_6_diodes", "sensor_packet", 0x1234, {
        "t_us": T0 + 100_000,
        "mag_B_nT": [21234.5, -4567.25, 38901.125],
        "gyro_B_rad_s": [0.0078125, -0.015625, 0.125],
        "n_diodes": 6,
        "diode_current_uA": [512.5, 0.0, 1023.75, 12.125, 250.0, 768.875, 0.0, 0.0],
        "diode_valid_mask": 0x3F,
        "gps_r_E_m": [-2694045.5, -4293642.0, 3857878.0],
        "valid": ["MAG", "GYRO", "DIODES", "GPS"],
        "fault": [],
        "coil_on": False,
    }),
    ("sensor_packet_0_diodes", "sensor_packet", 0x00FF, {
        "t_us": T0 + 200_000,
        "mag_B_nT": [-18000.0, 2500.75, -41000.5],
        "gyro_B_rad_s": [-0.0009765625, 0.001953125, -0.0625],
        "n_diodes": 0,
        "diode_current_uA": [0.0] * 8,
        "diode_valid_mask": 0x00,
        "gps_r_E_m": [6771000.0, -1024.5, 0.5],
        "valid": ["MAG", "GYRO", "GPS"],
        "fault": ["GPS_STALE"],
        "coil_on": True,
    }),
    ("sensor_packet_8_diodes", "sensor_packet", 0x8001, {
        "t_us": T0 + 300_000,
        "mag_B_nT": [9999999.0, -10000000.0, -0.0],
        "gyro_B_rad_s": [-100.0, 99.9921875, 100.0],
        "n_diodes": 8,
        "diode_current_uA": [
            -1000000.0, 1000000.0, 999999.9375, -0.0625,
            3.0517578125e-05, 65535.5, -12345.75, 7.0,
        ],
        "diode_valid_mask": 0xFF,
        "gps_r_E_m": [-100000000.0, 99999992.0, 1.0],
        "valid": ["MAG", "GYRO", "DIODES", "GPS"],
        "fault": ["MAG_SATURATED", "GYRO_SATURATED", "DIODE_SATURATED"],
        "coil_on": False,
    }),
    ("sensor_packet_nan_gyro", "sensor_packet", 0x7FFE, {
        "t_us": T0 + 400_000,
        "mag_B_nT": [1.5, -2.25, 3.125],
        "gyro_B_rad_s": [NAN, NAN, NAN],
        "n_diodes": 6,
        "diode_current_uA": [1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 0.0, 0.0],
        "diode_valid_mask": 0x2D,
        "gps_r_E_m": [0.0, 0.0, 0.0],
        "valid": ["MAG", "DIODES"],
        "fault": ["BUS_ERROR"],
        "coil_on": True,
    }),
    ("actuator_command_dipole", "actuator_command", 0x0100, {
        "t_us": T0 + 100_000,
        "mode": "DIPOLE",
        "dipole_B_Am2": [0.0625, -0.1875, 100.0],
        "coil_duty": [0.0, 0.0, 0.0],
        "on_time_us": 0x00987654,
    }),
    ("actuator_command_duty", "actuator_command", 0xABCD, {
        "t_us": T0 + 200_000,
        "mode": "DUTY",
        "dipole_B_Am2": [0.0, -100.0, 0.0],
        "coil_duty": [-1.0, 0.5, 0.999755859375],
        "on_time_us": 10000000,
    }),
    ("actuator_command_off", "actuator_command", 0x00FE, {
        "t_us": T0 + 300_000,
        "mode": "OFF",
        "dipole_B_Am2": [0.0, 0.0, 0.0],
        "coil_duty": [0.0, 0.0, 0.0],
        "on_time_us": 0,
    }),
    ("telemetry", "telemetry", 0x2345, {
        "t_us": T0 + 100_000,
        "step": 0x89ABCDEF,
        "mode": "SUN_POINT",
        "q_BN": [0.5, -0.5, 0.5, 0.5],
        "omega_BN_B_rad_s": [0.001953125, -0.0009765625, 0.0625],
        "gyro_bias_B_rad_s": [-1.0, 0.0001220703125, 3.0517578125e-05],
        "cov_diag": [9.5367431640625e-07, 0.0, 999999.9375, 0.25, 1.5, 1000000.0],
        "sun_B": [0.75, -0.5, 0.4375],
        "dipole_B_Am2": [-0.125, 0.25, -100.0],
        "est": ["INITIALISED", "MAG_USED", "SUN_USED", "SUN_VALID"],
        "fault": ["ACTUATOR_SATURATED"],
        "mag_cal_state": "CONVERGED",
        "mag_cal_progress_pct": 100,
        "diode_cal_state": "COLLECTING",
        "diode_cal_progress_pct": 37,
        "rx_rejected": 0x01020304,
        "sensor_rejected": 0xFEDCBA98,
        "innov_rejected": 0x0000ABCD,
        "cmd_rejected": 0,
    }),
    ("telemetry_eclipse_faults", "telemetry", 0x2346, {
        "t_us": T0 + 200_000,
        "step": 0xFFFFFFFF,
        "mode": "DETUMBLE",
        "q_BN": [1.0009765625, -0.0, 0.0, -1.0009765625],
        "omega_BN_B_rad_s": [-99.9921875, 100.0, -0.5],
        "gyro_bias_B_rad_s": [1.0, -0.0078125, 0.0],
        "cov_diag": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        "sun_B": [0.0, 0.0, 0.0],
        "dipole_B_Am2": [12.5, -37.75, 99.875],
        "est": ["INITIALISED", "MAG_USED", "ECLIPSE", "MAG_GATED", "SUN_GATED", "COV_RESET"],
        "fault": ["MAG_LOSS", "GYRO_LOSS", "SUN_LOSS", "NONFINITE_INPUT", "DIVERGED",
                  "LINK_TIMEOUT", "CAL_FAILED"],
        "mag_cal_state": "FAILED",
        "mag_cal_progress_pct": 0,
        "diode_cal_state": "ABORTED",
        "diode_cal_progress_pct": 99,
        "rx_rejected": 0xFFFFFFFF,
        "sensor_rejected": 0x00010000,
        "innov_rejected": 0x7FFFFFFF,
        "cmd_rejected": 0x80000000,
    }),
    ("box_command", "box_command", 0xFE01, {
        "t_us": T0 + 100_000,
        "enable": ["LEDS", "HELMHOLTZ"],
        "led_duty": [0.0, 1.0, 0.5, 0.25, 0.125, 0.999755859375],
        "helmholtz_B_nT": [-200000.0, 199999.984375, 12345.5],
    }),
    ("box_measurement", "box_measurement", 0xFE02, {
        "t_us": T0 + 100_000,
        "panel_mag_nT": [
            [21000.5, -4500.25, 38000.125],
            [-21000.5, 4500.25, -38000.125],
            [1999999.875, -1999999.875, 0.0],
            [-2000000.0, 2000000.0, -0.0],
            [0.0078125, -0.0078125, 16384.0],
            [123456.75, -654321.5, 65536.0],
        ],
        "panel_ok_mask": 0x3F,
        "coil_current_A": [-10.0, 9.99951171875, 0.0078125],
        "status": ["HELMHOLTZ_ON", "LEDS_ON", "I2C_ERROR"],
    }),
    ("command_set_mode", "command", 0x3000, {
        "cmd_seq": 0xBEEF,
        "opcode": "SET_MODE",
        "mode": "SUN_POINT",
        "cal_target": "NONE",
        "param_id": 0,
        "param_value": 0.0,
    }),
    ("command_param_set", "command", 0x3001, {
        "cmd_seq": 0x1234,
        "opcode": "PARAM_SET",
        "mode": "BOOT",
        "cal_target": "NONE",
        "param_id": 0xA55A,
        "param_value": -0.0009765625,
    }),
    ("command_cal_start", "command", 0x3002, {
        "cmd_seq": 0x0100,
        "opcode": "CAL_START",
        "mode": "MAG_CAL",
        "cal_target": "DIODES",
        "param_id": 0xFFFF,
        "param_value": -123456.5,
    }),
    ("command_ack", "command_ack", 0xFFFF, {
        "cmd_seq": 0x1234,
        "opcode": "PARAM_SET",
        "result": "OK",
        "mode": "ESTIMATE",
        "value": -0.0009765625,
    }),
    ("command_ack_busy", "command_ack", 0x0002, {
        "cmd_seq": 0xBEEF,
        "opcode": "CAL_ABORT",
        "result": "BUSY",
        "mode": "NADIR_POINT",
        "value": 0.0,
    }),
]


# --------------------------------------------------------------------------
# Cross-checks against the PyPI packages


class GoldenError(Exception):
    pass


def import_reference_packages() -> tuple[Any, Any]:
    missing = []
    try:
        import cobs.cobs as pypi_cobs
    except ImportError:
        pypi_cobs = None
        missing.append("cobs")
    try:
        import crc32c as pypi_crc32c
    except ImportError:
        pypi_crc32c = None
        missing.append("crc32c")
    if missing:
        raise GoldenError(
            f"the PyPI package(s) {', '.join(missing)} are not installed in {sys.executable}.\n"
            f"golden_frames.py cross-checks its COBS and CRC-32C against them. Run `make golden`\n"
            f"(it creates a venv with them), or install them yourself:\n"
            f"    python3 -m venv .venv-tools && .venv-tools/bin/pip install -r {REQUIREMENTS}\n"
            f"    .venv-tools/bin/python tools/golden_frames.py"
        )
    return pypi_cobs, pypi_crc32c


def check_primitives(pypi_cobs: Any, pypi_crc32c: Any) -> None:
    """CRC check value, and COBS on edge cases, before any frame."""
    check = b"123456789"
    for who, value in (("adcs_protocol.crc32c", ap.crc32c(check)),
                       ("crc32c.crc32c", pypi_crc32c.crc32c(check))):
        if value != 0xE3069283:
            raise GoldenError(f"{who}(b'123456789') = 0x{value:08X}, expected 0xE3069283")
    rng = random.Random(20270101)
    samples = [b"", b"\x00", b"\x00\x00", b"\x01", b"\x11\x00\x22"]
    for n in (253, 254, 255, 508, 509):
        samples += [b"\x01" * n, b"\x01" * n + b"\x00", b"\x00" + b"\x02" * n]
    for _ in range(300):
        n = rng.randrange(0, 600)
        zero_rate = rng.choice((0.0, 0.01, 0.2, 0.9))
        samples.append(bytes(0 if rng.random() < zero_rate else rng.randrange(1, 256)
                             for _ in range(n)))
    for s in samples:
        mine, theirs = ap.cobs_encode(s), pypi_cobs.encode(s)
        if mine != theirs:
            raise GoldenError(f"COBS encodings disagree for {s.hex()}: {mine.hex()} vs {theirs.hex()}")
        if ap.cobs_decode(mine) != s:
            raise GoldenError(f"adcs_protocol.cobs_decode does not invert the encoding of {s.hex()}")
        if ap.crc32c(s) != pypi_crc32c.crc32c(s):
            raise GoldenError(f"CRC-32C implementations disagree for {s.hex()}")


def _wire_value(f: ap.FieldDef, v: Any) -> Any:
    """Normalise a case value the way the decoder returns it (numeric)."""
    if f.kind == "enum":
        return f.ref.value_of(v)
    if f.kind == "flags":
        return f.ref.value_of(v)
    if f.kind == "bool":
        return bool(v)
    if f.kind == "f32":
        return ap.f32_bits(v)
    return v


def _compare(f: ap.FieldDef, expect: Any, got: Any, where: str, depth: int = 0) -> None:
    if depth < len(f.dims):
        if len(expect) != len(got):
            raise GoldenError(f"{where}: {len(got)} elements decoded, {len(expect)} encoded")
        for i, (e, g) in enumerate(zip(expect, got)):
            _compare(f, e, g, f"{where}[{i}]", depth + 1)
        return
    e = _wire_value(f, expect)
    g = ap.f32_bits(got) if f.kind == "f32" else got
    if e != g:
        raise GoldenError(f"{where}: decoded {got!r}, encoded {expect!r}")


def build_frames(schema: ap.Schema, pypi_cobs: Any, pypi_crc32c: Any) -> list[dict[str, Any]]:
    out = []
    names, seqs = set(), set()
    for case_name, msg_name, seq, values in CASES:
        if case_name in names or seq in seqs:
            raise GoldenError(f"{case_name}: duplicate case name or sequence number")
        names.add(case_name)
        seqs.add(seq)
        md = schema.message(msg_name)
        values = dict(values)
        if msg_name == "version":
            values["schema_hash"] = schema.hash
        for f in md.fields:
            for x in _leaves(values[f.name]):
                if f.kind == "f32" and not math.isnan(x) and ap.f32(x) != x:
                    raise GoldenError(f"{case_name}.{f.name}: {x!r} is not exact in binary32")
        payload = schema.encode_payload(md.name, values)
        raw = schema.build_raw_frame(md.id, seq, payload)
        body, crc = raw[:-4], int.from_bytes(raw[-4:], "little")
        if pypi_crc32c.crc32c(body) != crc or ap.crc32c(body) != crc:
            raise GoldenError(f"{case_name}: CRC-32C disagrees with the crc32c package")
        encoded = ap.cobs_encode(raw)
        if encoded != pypi_cobs.encode(raw):
            raise GoldenError(f"{case_name}: COBS encoding disagrees with the cobs package")
        if pypi_cobs.decode(encoded) != raw:
            raise GoldenError(f"{case_name}: the cobs package does not decode the frame back")
        frame = encoded + b"\x00"
        if frame != schema.encode_frame(md.name, values, seq):
            raise GoldenError(f"{case_name}: encode_frame differs from the step-by-step encoding")
        if len(frame) != len(payload) + 15:
            raise GoldenError(f"{case_name}: frame of {len(frame)} bytes, payload {len(payload)}")
        if 0 in frame[:-1]:
            raise GoldenError(f"{case_name}: zero byte inside the encoded frame")
        # Round trip through the decoder, and canonical re-encoding.
        dec = schema.decode_frame(frame)
        if (dec.msg_id, dec.seq, dec.payload) != (md.id, seq, payload):
            raise GoldenError(f"{case_name}: header or payload changed in the round trip")
        for f in md.fields:
            expect = values[f.name]
            if f.count is not None:
                expect = expect[: values[f.count]]
            _compare(f, expect, dec.fields[f.name], f"{case_name}.{f.name}")
        if schema.encode_payload(md.name, dec.fields) != payload:
            raise GoldenError(f"{case_name}: decoded message re-encodes differently")
        if msg_name == "sensor_packet" and any(math.isnan(x) for x in _leaves(values["gyro_B_rad_s"])):
            if NAN_BITS.to_bytes(4, "little") not in payload:
                raise GoldenError(f"{case_name}: NaN not encoded as 0x{NAN_BITS:08X}")
        out.append({"name": case_name, "msg": md, "seq": seq, "values": values,
                    "payload_len": len(payload), "frame": frame})
    covered = {c["msg"].name for c in out}
    if covered != set(schema.messages):
        raise GoldenError(f"no golden case for {sorted(set(schema.messages) - covered)}")
    return out


def _leaves(v: Any) -> list[Any]:
    if isinstance(v, list):
        return [x for e in v for x in _leaves(e)]
    return [v]


# --------------------------------------------------------------------------
# C output

_C_INT = {"u8": "uint8_t", "u16": "uint16_t", "u32": "uint32_t", "u64": "uint64_t",
          "i8": "int8_t", "i16": "int16_t", "i32": "int32_t", "i64": "int64_t"}


def c_float(x: float) -> str:
    if math.isnan(x):
        if ap.f32_bits(x) != NAN_BITS:
            raise GoldenError(f"only the NaN 0x{NAN_BITS:08X} can be written as NAN")
        return "NAN"
    if math.isinf(x):
        return "INFINITY" if x > 0 else "-INFINITY"
    text = repr(float(x))
    # repr is the shortest decimal that reads back as this double; as the
    # double is a binary32 value, the literal with `f` reads back as it too.
    if float(text) != x or ap.f32(float(text)) != x:
        raise GoldenError(f"cannot print {x!r} exactly")
    return text + "f"


def c_int(ctype: str, v: int) -> str:
    if ctype == "uint64_t":
        return f"{v}ULL"
    if ctype == "int64_t":
        if v == -(1 << 63):
            return "(int64_t)(-9223372036854775807LL - 1)"
        return f"(int64_t){v}LL"
    if ctype.startswith("u"):
        return f"({ctype})0x{v:X}u" if v > 0xFF else f"({ctype}){v}u"
    return f"({ctype})({v})"


def c_value(schema: ap.Schema, f: ap.FieldDef, v: Any) -> str:
    if f.kind == "f32":
        return c_float(v)
    if f.kind == "bool":
        return "true" if v else "false"
    if f.kind == "enum":
        iv = f.ref.value_of(v)
        return f"ADCS_{f.ref.name.upper()}_{f.ref.names[iv]}"
    if f.kind == "flags":
        iv = f.ref.value_of(v)
        ctype = _C_INT[f.ref.type]
        names = f.ref.names_of(iv)
        if not names:
            return f"({ctype})0u"
        return f"({ctype})(" + " | ".join(f"ADCS_{f.ref.name.upper()}_{n}" for n in names) + ")"
    return c_int(_C_INT[f.type], v)


def _c_assignments(schema: ap.Schema, case: dict[str, Any]) -> list[str]:
    md = case["msg"]
    lines = []
    for f in md.fields:
        v = case["values"][f.name]
        if not f.dims:
            lines.append(f"    msg->u.{md.name}.{f.name} = {c_value(schema, f, v)};")
            continue
        flat = _leaves(v)
        if len(flat) != f.elements:
            raise GoldenError(f"{case['name']}.{f.name}: give all {f.elements} elements")
        for k, x in enumerate(flat):
            idx, rest = [], k
            for d in reversed(f.dims):
                idx.append(rest % d)
                rest //= d
            sub = "".join(f"[{i}]" for i in reversed(idx))
            lines.append(f"    msg->u.{md.name}.{f.name}{sub} = {c_value(schema, f, x)};")
    return lines


def render_c(schema: ap.Schema, cases: list[dict[str, Any]]) -> str:
    o: list[str] = []
    o.append("/*")
    o.append(" * Generated by tools/golden_frames.py -- do not edit.")
    o.append(" * Regenerate with `make golden` and review the diff.")
    o.append(" *")
    o.append(f" * Schema hash 0x{schema.hash:08X}, protocol version {schema.version}.")
    o.append(" * Frames encoded by tools/adcs_protocol.py; COBS and CRC-32C cross-checked")
    o.append(" * against the PyPI packages cobs and crc32c (tools/requirements-tools.txt).")
    o.append(" */")
    o.append('#include "golden_frames.h"')
    o.append("")
    o.append("#include <math.h>")
    o.append("#include <stdbool.h>")
    o.append("#include <string.h>")
    o.append("")
    o.append(f"/* Schema hash these frames were made for: 0x{schema.hash:08X}. */")
    o.append("")
    for c in cases:
        md, name = c["msg"], c["name"]
        o.append(f"/* {name}: {md.name} (id {md.id}), seq 0x{c['seq']:04X}, "
                 f"payload {c['payload_len']} bytes, frame {len(c['frame'])} bytes */")
        o.append(f"static void fill_{name}(adcs_msg_t *msg)")
        o.append("{")
        o.append("    memset(msg, 0, sizeof *msg);")
        o.append(f"    msg->id = ADCS_MSG_{md.name.upper()};")
        o += _c_assignments(schema, c)
        o.append("}")
        o.append("")
        o.append(f"static const uint8_t frame_{name}[{len(c['frame'])}] = {{")
        fr = c["frame"]
        for i in range(0, len(fr), 12):
            o.append("    " + ", ".join(f"0x{b:02X}" for b in fr[i:i + 12]) + ",")
        o.append("};")
        o.append("")
    o.append("const golden_case_t golden_cases[] = {")
    for c in cases:
        md, name = c["msg"], c["name"]
        o.append(f'    {{ "{name}", (uint8_t)ADCS_MSG_{md.name.upper()}, '
                 f"(uint16_t)0x{c['seq']:04X}u, fill_{name},")
        o.append(f"      frame_{name}, sizeof frame_{name}, {c['payload_len']}u }},")
    o.append("};")
    o.append("")
    o.append("const size_t golden_case_count = sizeof golden_cases / sizeof golden_cases[0];")
    return "\n".join(o) + "\n"


def render_txt(schema: ap.Schema, cases: list[dict[str, Any]]) -> str:
    o = [f"# generated by tools/golden_frames.py, do not edit; schema_hash 0x{schema.hash:08X}; "
         f"columns: case_name msg_id seq frame_hex (COBS-encoded, ending in the 00 delimiter)"]
    for c in cases:
        o.append(f"{c['name']} {c['msg'].id} {c['seq']} {c['frame'].hex()}")
    return "\n".join(o) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description="Generate tests/golden/golden_frames.c and frames.txt.")
    p.add_argument("--out", type=Path, default=DEFAULT_C, help=f"C output (default {DEFAULT_C.relative_to(REPO)})")
    p.add_argument("--txt", type=Path, default=DEFAULT_TXT, help=f"text output (default {DEFAULT_TXT.relative_to(REPO)})")
    p.add_argument("--schema", type=Path, default=None, help="schema TOML (default: the repository's)")
    p.add_argument("--check", action="store_true", help="compare with the files instead of writing; exit 1 if stale")
    p.add_argument("-q", "--quiet", action="store_true")
    args = p.parse_args(argv)
    try:
        pypi_cobs, pypi_crc32c = import_reference_packages()
        check_primitives(pypi_cobs, pypi_crc32c)
        schema = ap.load_schema(args.schema)
        cases = build_frames(schema, pypi_cobs, pypi_crc32c)
    except (GoldenError, ap.ProtocolError) as exc:
        print(f"golden_frames.py: error: {exc}", file=sys.stderr)
        return 2
    outputs = {args.out: render_c(schema, cases), args.txt: render_txt(schema, cases)}
    if args.check:
        stale = [str(path) for path, text in outputs.items()
                 if not path.exists() or path.read_text() != text]
        if stale:
            print(f"golden_frames.py: stale: {', '.join(stale)} (run make golden)", file=sys.stderr)
            return 1
        return 0
    for path, text in outputs.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    if not args.quiet:
        print(f"schema hash 0x{schema.hash:08X}: {len(cases)} golden cases")
        for c in cases:
            print(f"  {c['name']:<26} id {c['msg'].id}  seq 0x{c['seq']:04X}  "
                  f"payload {c['payload_len']:3d}  frame {len(c['frame']):3d}")
        print(f"wrote {args.out} and {args.txt}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
