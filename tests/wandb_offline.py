"""Read back a W&B offline run (``<run>/wandb/offline-run-*``) without W&B's servers: the
tests' independent view of what a ``logger=wandb`` run would upload."""

from __future__ import annotations

import json
import struct
from pathlib import Path


def wandb_records(run_dir: Path) -> list:
    """The records of a W&B offline run file (``run-*.wandb``: a LevelDB-style log of
    protobuf records in 32 KiB blocks, each chunk with a 7-byte header), read back here."""
    from wandb.proto import wandb_internal_pb2

    (path,) = (run_dir / "wandb").glob("offline-run-*/run-*.wandb")
    data, block, pos = path.read_bytes(), 32768, 7  # after the file header ":W&B", magic, version
    assert data[:4] == b":W&B"
    payloads, pending = [], b""
    while pos + 7 <= len(data):
        left = block - pos % block
        _, length, kind = struct.unpack("<IHB", data[pos : pos + 7]) if left >= 7 else (0, 0, 0)
        if left < 7 or (length, kind) == (0, 0):
            pos += left  # block padding
            continue
        chunk, pos = data[pos + 7 : pos + 7 + length], pos + 7 + length
        pending = chunk if kind in (1, 2) else pending + chunk  # FULL, FIRST | MIDDLE, LAST
        if kind in (1, 4):
            payloads.append(pending)
    records = []
    for payload in payloads:
        record = wandb_internal_pb2.Record()
        record.ParseFromString(payload)
        records.append(record)
    return records


def wandb_history(records: list) -> list[dict]:
    """The ``history`` rows (``run.log`` calls and synced TensorBoard points) of ``records``."""
    return [
        {
            item.key or "/".join(item.nested_key): json.loads(item.value_json)
            for item in record.history.item
        }
        for record in records
        if record.WhichOneof("record_type") == "history"
    ]


def wandb_artifact_files(records: list) -> list[set[str]]:
    """The file paths of each artifact the run logged, in order."""
    return [
        {content.path for content in record.artifact.manifest.contents}
        for record in records
        if record.HasField("artifact")
    ]
