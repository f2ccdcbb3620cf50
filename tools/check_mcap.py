#!/usr/bin/env python3
"""An independent reader of a `thinning` recording: the PyPI `mcap` package (and
`mcap-protobuf-support` to decode the protobuf messages from the schemas in the file), not our
Rust reader. Checks topics, schema names and encodings, one message per output time on every
topic, timestamps (every chunk and the statistics start at or after the first message), the
/stats JSON against its JSON Schema's required fields, the decoded Grid and RawImage, the scene
attachment and the `thinning` metadata.

    python3 tools/check_mcap.py REC.mcap [--outputs N] [--status completed|runaway|interrupted]

Prints one line per check and a closing `check_mcap: N passed, M failed`; exits 1 on a failure.
"""

import argparse
import json
import sys

from mcap.decoder import DecoderFactory as McapDecoderFactory
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

EPOCH_NS = 1_767_225_600 * 1_000_000_000  # 2026-01-01T00:00:00Z, simulated t = 0
TOPICS = {
    "/lambda3": ("foxglove.Grid", "protobuf", "protobuf"),
    "/lambda3/image": ("foxglove.RawImage", "protobuf", "protobuf"),
    "/stats": ("thinning.Stats", "jsonschema", "json"),
}
STATS_FIELDS = {"t", "e", "e_over_ec", "energy", "energy_homogeneous", "amplitude", "min_lambda3", "max_lambda3"}
FLOAT32 = 7  # foxglove.PackedElementField.NumericType


class JsonDecoderFactory(McapDecoderFactory):
    """Decodes `json` messages (the mcap package ships no JSON decoder)."""

    def decoder_for(self, message_encoding, schema):
        return json.loads if message_encoding == "json" else None


class Checks:
    def __init__(self):
        self.passed = 0
        self.failed = 0

    def check(self, ok, what):
        if ok:
            self.passed += 1
            print(f"ok    {what}")
        else:
            self.failed += 1
            print(f"FAIL  {what}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("recording")
    ap.add_argument("--outputs", type=int, help="expected number of output times")
    ap.add_argument("--status", choices=("completed", "runaway", "interrupted"), help="expected end status")
    args = ap.parse_args()
    c = Checks()

    with open(args.recording, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory(), JsonDecoderFactory()])
        try:
            summary = reader.get_summary()
        except Exception as e:  # a file without its footer: the mcap package cannot find a summary
            print(f"      {type(e).__name__}: {e}")
            summary = None
        c.check(summary is not None, "the file is finished (summary section present)")
        if summary is None:
            return c

        channels = {ch.topic: ch for ch in summary.channels.values()}
        c.check(set(channels) == set(TOPICS), f"topics {sorted(channels)}")
        for topic, (schema_name, schema_encoding, encoding) in TOPICS.items():
            ch = channels.get(topic)
            schema = summary.schemas.get(ch.schema_id) if ch else None
            got = (schema.name, schema.encoding, ch.message_encoding) if schema else None
            c.check(got == (schema_name, schema_encoding, encoding), f"{topic}: schema and encoding {got}")

        counts = {t: summary.statistics.channel_message_counts.get(ch.id, 0) for t, ch in channels.items()}
        c.check(len(set(counts.values())) == 1, f"one message per output time on every topic: {counts}")
        n = counts.get("/stats", 0)
        if args.outputs is not None:
            c.check(n == args.outputs, f"{n} output times, expected {args.outputs}")

        # every message, decoded
        times = {t: [] for t in TOPICS}
        stats = []
        grid_ok = image_ok = True
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            times[channel.topic].append(message.log_time)
            if channel.topic == "/stats":
                stats.append(decoded)
            elif channel.topic == "/lambda3":
                fields = [(fl.name, fl.offset, fl.type) for fl in decoded.fields]
                rows = len(decoded.data) // (4 * decoded.column_count) if decoded.column_count else 0
                grid_ok &= (
                    fields == [("lambda3", 0, FLOAT32)]
                    and decoded.cell_stride == 4
                    and decoded.row_stride == 4 * decoded.column_count
                    and len(decoded.data) == 4 * decoded.column_count * rows
                    and decoded.cell_size.x > 0
                    and decoded.cell_size.y > 0
                )
            else:
                image_ok &= (
                    decoded.encoding == "rgb8"
                    and decoded.step == 3 * decoded.width
                    and len(decoded.data) == decoded.step * decoded.height
                )
        c.check(all(len(v) == n for v in times.values()), "messages read equal the summary's counts")
        c.check(times["/stats"] == times["/lambda3"] == times["/lambda3/image"], "the topics share their timestamps")
        ts = times["/stats"]
        c.check(bool(ts) and ts[0] >= EPOCH_NS and all(b > a for a, b in zip(ts, ts[1:])),
                "log_time >= the 2026-01-01 epoch and increasing")
        c.check(grid_ok, "/lambda3: one FLOAT32 field 'lambda3', consistent strides and data")
        c.check(image_ok, "/lambda3/image: rgb8 with consistent step and data")

        # Foxglove starts its timeline at the earliest chunk's message_start_time: no chunk may
        # start before the first message (a chunk of schemas and channels alone is indexed at 0)
        first = min((t for v in times.values() for t in v), default=None)
        starts = [ci.message_start_time for ci in summary.chunk_indexes]
        c.check(first is not None and first > 0 and bool(starts) and all(s >= first for s in starts),
                f"every chunk starts at or after the first log_time {first}: earliest {min(starts, default=None)}")
        c.check(summary.statistics.message_start_time == first,
                f"statistics.message_start_time {summary.statistics.message_start_time} == the first log_time")

        stats_schema = json.loads(summary.schemas[channels["/stats"].schema_id].data)
        c.check(set(stats_schema.get("required", [])) == STATS_FIELDS, "/stats schema requires the pinned fields")
        c.check(all(set(s) == STATS_FIELDS for s in stats), "every /stats message has exactly the pinned fields")
        c.check(all(abs(s["t"] - (t - EPOCH_NS) * 1e-9) < 1e-6 for s, t in zip(stats, ts)),
                "/stats t equals log_time - epoch")

        attachments = list(reader.iter_attachments())
        c.check([(a.name, a.media_type) for a in attachments] == [("scene.toml", "application/toml")],
                "the scene is attached as application/toml")
        c.check(bool(attachments) and b"[grid]" in attachments[0].data, "the attached scene has a [grid] section")
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
        run = meta.get("thinning", {})
        c.check({"version", "seed", "grid", "scheme", "e_c"} <= set(run), f"metadata 'thinning' {sorted(run)}")
        status = meta.get("thinning.end", {}).get("status")
        c.check(status in ("completed", "runaway", "interrupted"),
                f"metadata 'thinning.end' says how the run ended: {meta.get('thinning.end')}")
        if args.status is not None:
            c.check(status == args.status, f"the run ended {status}, expected {args.status}")
    return c


if __name__ == "__main__":
    checks = main()
    print(f"check_mcap: {checks.passed} passed, {checks.failed} failed")
    sys.exit(1 if checks.failed else 0)
