"""The resumable results table of a study (``results.csv``) and its folder (``study.json``)."""

from __future__ import annotations

import csv
import datetime
import io
import json
import math
import os
import re
from pathlib import Path

from hisnet.errors import Issue, SchemaError

from .study import RESULTS_CSV, ROW_STATUSES, STUDY_JSON, Study, Variant


# -- the results table ---------------------------------------------------------------------------
class ResultsTable:
    """``DIR/results.csv``: read on resume, one row appended and synced to disk per variant."""

    def __init__(self, path: Path, columns: list[str]):
        self.path = path
        self.columns = columns
        self.rows: list[dict[str, str]] = []

    def open(self) -> None:
        """Read the rows already written (dropping a last line cut short by a crash) or write
        the header."""
        if self.path.exists() and self.path.stat().st_size > 0:
            data = self.path.read_bytes()
            if not data.endswith(b"\n"):
                data = data[: data.rfind(b"\n") + 1]
                with open(self.path, "r+b") as fh:
                    fh.truncate(len(data))
            try:
                text = data.decode("utf-8")
            except UnicodeDecodeError as exc:
                raise SchemaError(
                    [self._bad(data[: exc.start].count(b"\n") + 1, "a row that is not UTF-8 text")]
                ) from None
            reader = csv.reader(io.StringIO(text))
            header = next(reader, None)
            if header != self.columns:
                raise SchemaError(
                    [
                        Issue(
                            "schema",
                            "",
                            "the table's columns are not this study's",
                            file=str(self.path),
                            line=1,
                            expected=",".join(self.columns),
                            found=",".join(header or []),
                            hint="write the study into an empty folder",
                        )
                    ]
                )
            self.rows = []
            for row in reader:
                if row:
                    self._check_row(reader.line_num, row)
                    self.rows.append(dict(zip(header, row)))
        else:
            self.path.write_text(_csv_line(self.columns))

    def _bad(self, line: int, found: str) -> Issue:
        return Issue(
            "schema",
            "",
            f"row at line {line} is not a row this study writes: {found}",
            file=str(self.path),
            line=line,
            expected=f"{len(self.columns)} values: " + ",".join(self.columns)[:200],
            found=found,
            hint="delete that line (its variant runs again on resume), or write the study into another folder",
        )

    def _check_row(self, line: int, row: list[str]) -> None:
        """A row read back on resume must be one this table wrote: its width, an id (a word), a
        known status and numbers in the numeric columns."""
        problem = None
        if len(row) != len(self.columns):
            problem = f"{len(row)} values"
        else:
            values = dict(zip(self.columns, row))
            if not re.fullmatch(r"[0-9A-Za-z_-]{1,64}", values.get("id", "")):
                problem = f"id {values.get('id', '')[:40]!r}"
            elif values.get("status") not in ROW_STATUSES:
                problem = f"status {values.get('status', '')[:40]!r}"
            else:
                for col in self.columns:
                    if col.endswith("]") or col == "wall_s":
                        v = values[col]
                        try:
                            if v:
                                float(v)
                        except ValueError:
                            problem = f"{col} = {v[:40]!r}, not a number"
                            break
        if problem:
            raise SchemaError([self._bad(line, problem)])

    def done(self) -> set[str]:
        return {row["id"] for row in self.rows}

    def append(self, row: dict[str, str]) -> None:
        with open(self.path, "a", newline="") as fh:
            fh.write(_csv_line([row.get(c, "") for c in self.columns]))
            fh.flush()
            os.fsync(fh.fileno())
        self.rows.append(row)


def _csv_line(values: list[str]) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow(values)
    return buf.getvalue()


def _fmt(x: float) -> str:
    return repr(float(x)) if math.isfinite(x) else str(float(x))


def table_row(study: Study, variant: Variant, outcome: dict) -> dict[str, str]:
    """One CSV row from a variant and the outcome :func:`run_variant` returned."""
    row = {"id": variant.id, "variant": str(variant.index)}
    for p in study.parameters:
        v = variant.si[p.path]
        row[p.column] = _fmt(v) if p.numeric else str(v)
    for col, _ in study.figure_columns():
        row[col] = _fmt(outcome["figures"][col]) if col in outcome["figures"] else ""
    row.update(status=outcome["status"], failure=outcome["failure"], wall_s=f"{outcome['wall_s']:.3f}")
    return row


def _prepare_folder(study: Study, out: Path) -> ResultsTable:
    """Create ``out`` or check it holds this study; returns the opened results table."""
    out.mkdir(parents=True, exist_ok=True)
    meta_path = out / STUDY_JSON
    csv_path = out / RESULTS_CSV
    sha = study.sha256
    if meta_path.exists():
        try:
            meta = json.loads(meta_path.read_bytes().decode("utf-8"))
        except (ValueError, RecursionError) as exc:
            raise SchemaError(
                [Issue("schema", "", f"not a study record: {exc.__class__.__name__}: {exc}", file=str(meta_path))]
            ) from None
        if not isinstance(meta, dict):
            raise SchemaError(
                [Issue("schema", "", f"not a study record: a JSON {type(meta).__name__}", file=str(meta_path))]
            )
        if meta.get("study_sha256") != sha:
            old = meta.get("definition", {})
            new = study.definition()
            differ = [k for k in new if old.get(k) != new[k]] or ["definition"]
            raise SchemaError(
                [
                    Issue(
                        "schema",
                        "study_sha256",
                        f"{out} holds the results of another study ({meta.get('study_file')}): "
                        f"its {', '.join(differ)} differ from {study.file}'s",
                        file=str(meta_path),
                        expected=f"study_sha256 {sha[:16]}...",
                        found=f"study_sha256 {str(meta.get('study_sha256'))[:16]}...",
                        hint="write this study into another folder (--out), or delete that one",
                    )
                ]
            )
    elif csv_path.exists():
        raise SchemaError(
            [
                Issue(
                    "schema",
                    "",
                    f"{out} has a {RESULTS_CSV} but no {STUDY_JSON}: not written by `hisnet sweep`",
                    file=str(csv_path),
                    hint="write the study into another folder (--out)",
                )
            ]
        )
    else:
        from hisnet import __version__

        record = {
            "study_file": study.file,
            "study_sha256": sha,
            "circuit": study.circuit_file,
            "variants": len(study.variants),
            "columns": study.columns(),
            "hisnet_version": __version__,
            "created": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "definition": study.definition(),
        }
        tmp = out / f".{STUDY_JSON}.tmp"
        tmp.write_text(json.dumps(record, indent=2))
        os.replace(tmp, meta_path)
    table = ResultsTable(csv_path, study.columns())
    table.open()
    return table
