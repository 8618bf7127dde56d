"""A run's logs across interruptions: SB3's ``progress.csv`` continued, ``metrics.jsonl`` cut back to the checkpoint.

A resumed run recomputes the iterations after its last checkpoint, so the rows logged past it are
dropped first and the logs read as one uninterrupted run. TensorBoard's event files, one per session,
are folded into the run's first one (:func:`merge_event_files`), so that a finished run has one per
model however often it was resumed.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

from stable_baselines3.common.logger import CSVOutputFormat

from prcli.io import atomic_write_text


class AppendingCSVOutputFormat(CSVOutputFormat):
    """SB3's CSV writer, continuing an existing ``progress.csv`` instead of truncating it (``"w+"``).

    The file is opened ``"r+"`` so that SB3's rewrite of the header when new keys appear (seek to 0,
    rewrite every line) still works; the existing header's keys are the starting columns.
    """

    def __init__(self, filename: str) -> None:
        path = Path(filename)
        if not path.is_file() or path.stat().st_size == 0:
            super().__init__(filename)
            return
        self.file = open(path, "r+")  # noqa: SIM115 - closed by Logger.close like SB3's own
        header = self.file.readline().rstrip("\n")
        self.keys = header.split(",") if header else []
        self.separator, self.quotechar = ",", '"'
        self.file.seek(0, 2)


def truncate_progress(path: Path, num_timesteps: int) -> None:
    """Drop ``progress.csv`` rows logged past the checkpoint (``time/total_timesteps`` beyond it)."""
    if not path.is_file() or path.stat().st_size == 0:
        return
    text = path.read_text()
    rows = list(csv.reader(io.StringIO(text)))
    if not rows or "time/total_timesteps" not in rows[0]:
        return
    col = rows[0].index("time/total_timesteps")

    def past(row: list[str]) -> bool:
        try:
            return float(row[col]) > num_timesteps
        except (IndexError, ValueError):
            return False

    keep = [r for r in rows[1:] if not past(r)]
    if len(keep) == len(rows) - 1:
        return
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows([rows[0], *keep])
    atomic_write_text(path, buf.getvalue())


def truncate_metrics(path: Path, iteration: int) -> None:
    """Drop metric rows past the checkpoint (they will be recomputed)."""
    if not path.exists():
        return
    rows = [line for line in path.read_text().splitlines() if line.strip()]
    keep = []
    for line in rows:
        try:
            if json.loads(line)["iteration"] <= iteration:
                keep.append(line)
        except (json.JSONDecodeError, KeyError):
            break
    atomic_write_text(path, "".join(k + "\n" for k in keep))


#: TensorBoard's event files: ``events.out.tfevents.<unix time>.<host>.<pid>.<n>`` (the first one's name
#: dates the run, :mod:`prcli.experiments.provenance`)
EVENT_FILES = "events.out.tfevents.*"


def merge_event_files(folder: Path, num_timesteps: int | None = None) -> None:
    """Fold every TensorBoard event file in ``folder`` into the earliest one (which keeps its name).

    ``num_timesteps``: drop the events logged past this step (a resume's checkpoint: those steps are
    trained again). One file with nothing to drop is left untouched; the merge is written atomically.
    """
    from tensorboard.backend.event_processing.event_file_loader import RawEventFileLoader
    from tensorboard.compat.proto import event_pb2
    from tensorboard.summary.writer.record_writer import RecordWriter

    from prcli.io import atomic_write

    files = sorted(folder.glob(EVENT_FILES), key=lambda p: (p.name.split(".")[3], p.name))
    if not files:
        return
    records: list[bytes] = []
    dropped = False
    for k, path in enumerate(files):
        for raw in RawEventFileLoader(str(path)).Load():
            event = event_pb2.Event.FromString(raw)
            if event.HasField("file_version"):
                dropped |= k > 0
                if k > 0:  # one header: the first file's
                    continue
            elif num_timesteps is not None and event.step > num_timesteps:
                dropped = True
                continue
            records.append(raw)
    if len(files) == 1 and not dropped:
        return

    def write(tmp: Path) -> None:
        with open(tmp, "wb") as f:
            writer = RecordWriter(f)
            for raw in records:
                writer.write(raw)
            writer.flush()

    atomic_write(files[0], write)
    for path in files[1:]:
        path.unlink()
