"""Recordings of poll rounds: write them as they happen, read them back (also cut off ones).

    writer = RecordingWriter("cell3.hsesrec", {"controller": "cell3", "interval": 0.1})
    recorder = Recorder(writer, snapshot_s=10)
    recorder.add(time.time(), await RoundReader(client, parse_targets(["D010"])).read())
    recorder.close()
    rec = Recording.open("cell3.hsesrec")          # rounds, state_at(i), index_at(t)

Modules: ``codec`` (protocol values <-> JSON), ``writer`` (gzip'd JSON lines, flushes, rotation),
``reader`` (tolerant reading), ``checks`` (every recorded field checked), ``recorder`` (changes
only, snapshots), ``rounds`` (one round read from a client), ``session_feed`` (a session's rounds
into a recording: the monitor's --record and the headless ``hses-tui record``), ``export`` (CSV
of a recording), ``timeline`` (alarms and status-bit changes).
Imports the protocol and client packages and the standard library only (no textual, no rich).
"""

from .reader import NotARecording, Recording, Round
from .recorder import Recorder
from .rounds import RoundReader, Target, labels, parse_targets, read_values
from .writer import RecordingError, RecordingWriter

__all__ = ["NotARecording", "Recording", "Round", "Recorder", "RecordingError", "RecordingWriter",
           "RoundReader", "Target", "labels", "parse_targets", "read_values"]
