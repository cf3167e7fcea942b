"""Cross-checks between the C generator, the generated header and the
independent Python reference codec, and the generator's schema rules.

Run with `python3 -m unittest discover -s tests/python` (make test does).
Standard library only.
"""

import re
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))

import adcs_protocol  # noqa: E402  (independent reference, tools/adcs_protocol.py)
import gen_messages  # noqa: E402  (the C generator)

HEADER = (ROOT / "common/include/adcs/messages.h").read_text(encoding="utf-8")
SCHEMA_TEXT = (ROOT / "common/schema/adcs_messages.toml").read_text(encoding="utf-8")


def header_macro(name: str) -> int:
    m = re.search(rf"^#define {name} (0x[0-9A-F]+|[0-9]+)u$", HEADER, re.M)
    if m is None:
        raise AssertionError(f"{name} not in messages.h")
    return int(m.group(1), 0)


class ReferenceAgreesWithGeneratedC(unittest.TestCase):
    def setUp(self):
        self.ref = adcs_protocol.load_schema(ROOT / "common/schema/adcs_messages.toml")

    def test_schema_hash(self):
        self.assertEqual(self.ref.hash, header_macro("ADCS_SCHEMA_HASH"))

    def test_protocol_version(self):
        self.assertEqual(self.ref.version, header_macro("ADCS_PROTOCOL_VERSION"))

    def test_message_ids_and_sizes(self):
        self.assertEqual(len(self.ref.by_id), header_macro("ADCS_MSG_COUNT"))
        for msg_id, m in self.ref.by_id.items():
            up = m.name.upper()
            self.assertEqual(header_macro(f"ADCS_MSG_{up}"), msg_id)
            self.assertEqual(header_macro(f"ADCS_{up}_MIN_SIZE"), m.min_size, m.name)
            self.assertEqual(header_macro(f"ADCS_{up}_MAX_SIZE"), m.max_size, m.name)
        self.assertEqual(header_macro("ADCS_MSG_MAX_PAYLOAD"), self.ref.max_payload)

    def test_golden_frames_decode_and_reencode(self):
        lines = (ROOT / "tests/golden/frames.txt").read_text(encoding="ascii").splitlines()
        cases = [ln.split() for ln in lines if ln and not ln.startswith("#")]
        self.assertGreaterEqual(len(cases), 9)
        for name, msg_id, seq, hexframe in cases:
            frame = bytes.fromhex(hexframe)
            dec = self.ref.decode_frame(frame)
            self.assertEqual(dec.msg_id, int(msg_id), name)
            self.assertEqual(dec.seq, int(seq), name)
            again = self.ref.encode_frame(dec.msg_id, dec.fields, dec.seq)
            self.assertEqual(again, frame, name)
            self.assertEqual(len(frame), len(dec.payload) + 15, name)

    def test_reference_rejects_bad_crc(self):
        line = next(ln for ln in (ROOT / "tests/golden/frames.txt").read_text().splitlines()
                    if ln and not ln.startswith("#"))
        frame = bytearray(bytes.fromhex(line.split()[3]))
        raw = bytearray(adcs_protocol.cobs_decode(bytes(frame[:-1])))
        raw[10] ^= 0x01
        bad = adcs_protocol.cobs_encode(bytes(raw)) + b"\x00"
        with self.assertRaises(adcs_protocol.ProtocolError) as cm:
            self.ref.decode_frame(bad)
        self.assertEqual(cm.exception.reason, "crc")


class GeneratorRules(unittest.TestCase):
    """tools/gen_messages.py refuses schemas that break the versioning rules."""

    def load(self, text: str):
        with tempfile.TemporaryDirectory() as d:
            p = Path(d) / "s.toml"
            p.write_text(text, encoding="utf-8")
            return gen_messages.load_schema(p)

    def assertRefused(self, text: str, fragment: str):
        with self.assertRaises(gen_messages.SchemaError) as cm:
            self.load(text)
        self.assertIn(fragment, str(cm.exception))

    BASE = (
        '[protocol]\nname = "t"\nversion = 1\nretired_ids = [{retired}]\n'
        '[[message]]\nname = "a"\nid = 1\nfields = [{{ name = "x", type = "u8" }}]\n'
    )

    def test_shipped_schema_loads(self):
        s = gen_messages.load_schema(ROOT / "common/schema/adcs_messages.toml")
        self.assertEqual(s.hash, header_macro("ADCS_SCHEMA_HASH"))

    def test_duplicate_id(self):
        text = self.BASE.format(retired="") + (
            '[[message]]\nname = "b"\nid = 1\nfields = [{ name = "y", type = "u8" }]\n')
        self.assertRefused(text, "already used by a")

    def test_retired_id_reuse(self):
        self.assertRefused(self.BASE.format(retired="1"), "retired")

    def test_duplicate_enum_value(self):
        text = self.BASE.format(retired="") + (
            '[[enum]]\nname = "e"\nvalues = [{ name = "A", value = 1 }, { name = "B", value = 1 }]\n')
        self.assertRefused(text, "never reused")

    def test_duplicate_flag_bit(self):
        text = self.BASE.format(retired="") + (
            '[[flags]]\nname = "f"\ntype = "u8"\nbits = [{ name = "A", bit = 3 }, { name = "B", bit = 3 }]\n')
        self.assertRefused(text, "never reused")

    def test_count_must_precede_array(self):
        text = ('[protocol]\nversion = 1\n[[message]]\nname = "a"\nid = 1\nfields = ['
                '{ name = "v", type = "f32", dims = [4], count = "n" }, { name = "n", type = "u8" }]\n')
        self.assertRefused(text, "earlier field")

    def test_unknown_key(self):
        text = self.BASE.format(retired="").replace('type = "u8" }', 'type = "u8", unit = "m" }')
        self.assertRefused(text, "unknown key")

    def test_payload_limit(self):
        text = ('[protocol]\nversion = 1\n[[message]]\nname = "a"\nid = 1\nfields = ['
                '{ name = "v", type = "f32", dims = [61] }]\n')
        self.assertRefused(text, "payload <= 241")

    def test_doc_edits_keep_the_hash(self):
        a = self.load(SCHEMA_TEXT)
        b = self.load(SCHEMA_TEXT.replace('doc = "Who sent a frame."', 'doc = "Sender."'))
        c = self.load(SCHEMA_TEXT.replace("max = 100.0,", "max = 99.0,", 1))
        self.assertEqual(a.hash, b.hash)
        self.assertNotEqual(a.hash, c.hash)

    PARAM = ('[[param]]\nid = {id}\nname = "{name}"\ntype = "f32"\nunit = "s"\nmin = 0.0\n'
             'max = 10.0\ndefault = 1.0\nstorage = "x_s"\n')

    def test_param_retired_id_reuse(self):
        text = self.BASE.format(retired="").replace("retired_ids = []", "retired_ids = []\n"
                                                     "retired_param_ids = [0xF000]")
        self.assertRefused(text + self.PARAM.format(id=0xF000, name="A"), "retired")

    def test_param_duplicate_id_and_name(self):
        base = self.BASE.format(retired="") + self.PARAM.format(id=5, name="A")
        self.assertRefused(base + self.PARAM.format(id=5, name="B"), "already used by A")
        self.assertRefused(base + self.PARAM.format(id=6, name="A"), "used twice")
        arr = self.PARAM.format(id=3, name="V").replace("default = 1.0", "array = 3\ndefault = [1.0, 1.0, 1.0]")
        self.assertRefused(base + arr, "already used by A")  # 3, 4, 5: 5 is A's

    def test_param_default_in_range(self):
        text = self.BASE.format(retired="") + self.PARAM.format(id=5, name="A").replace(
            "default = 1.0", "default = 11.0")
        self.assertRefused(text, "outside")

    def test_param_hash_covers_the_wire_contract_only(self):
        # name, default, storage and doc do not enter the hash (docs/protocol.md,
        # "Versioning"); range, scale and type do; both implementations agree.
        def both(text):
            g = self.load(text)
            with tempfile.TemporaryDirectory() as d:
                path = Path(d) / "s.toml"
                path.write_text(text, encoding="utf-8")
                r = adcs_protocol.load_schema(path)
            self.assertEqual(g.hash, r.hash)
            return g.hash
        kp = 'name = "KP"\ntype = "f32"\nunit = "N m/rad"\nmin = 0.0\nmax = 1.0e-2\ndefault = 3.0e-8\n'
        self.assertIn(kp, SCHEMA_TEXT)
        a = both(SCHEMA_TEXT)
        for edit in (kp.replace('name = "KP"', 'name = "SUN_KP"'), kp.replace("3.0e-8", "4.0e-8")):
            self.assertEqual(a, both(SCHEMA_TEXT.replace(kp, edit)))
        self.assertEqual(a, both(SCHEMA_TEXT.replace('storage = "ctrl.pd.kp_Nm_rad"',
                                                     'storage = "ctrl.pd.kp"')))
        for edit in (kp.replace("max = 1.0e-2", "max = 2.0e-2"), kp.replace('unit = "N m/rad"',
                                                                            'unit = "N m/deg"')):
            self.assertNotEqual(a, both(SCHEMA_TEXT.replace(kp, edit)))

    def test_generated_files_are_current(self):
        r = subprocess.run([sys.executable, str(ROOT / "tools/gen_messages.py"), "--check"],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)


if __name__ == "__main__":
    unittest.main()
