"""Output files: checked directories, sanitised names, atomic writes, no symlinks."""

from __future__ import annotations

import os

import pytest

from slung.output import OutputDir, OutputError, safe_name


def test_a_new_directory_is_created_and_may_be_written_again(tmp_path):
    out = OutputDir(tmp_path / "new" / "deep").check()
    out.write_text("a.txt", "one")
    OutputDir(tmp_path / "new" / "deep").check().write_text("a.txt", "two")
    assert (tmp_path / "new" / "deep" / "a.txt").read_text() == "two"


def test_a_users_non_empty_directory_is_refused_unless_forced(tmp_path):
    (tmp_path / "mine.txt").write_text("keep me")
    with pytest.raises(OutputError, match="not empty.*--force"):
        OutputDir(tmp_path).check()
    OutputDir(tmp_path, force=True).check().write_text("report.md", "x")
    assert (tmp_path / "mine.txt").read_text() == "keep me"


def test_a_file_or_a_symlink_is_not_an_output_directory(tmp_path):
    (tmp_path / "f").write_text("")
    with pytest.raises(OutputError, match="not a directory"):
        OutputDir(tmp_path / "f").check()
    os.symlink(tmp_path, tmp_path / "link")
    with pytest.raises(OutputError, match="symbolic link"):
        OutputDir(tmp_path / "link").check()


def test_names_are_sanitised_and_stay_inside(tmp_path):
    out = OutputDir(tmp_path / "o").check()
    assert safe_name("../x") == "_x" and safe_name("/etc/passwd") == "_etc_passwd"
    assert safe_name("") == "unnamed" and safe_name("...") == "unnamed"
    path = out.write_text("../../escape", "x")
    assert path.parent == tmp_path / "o" and not (tmp_path / "escape").exists()


def test_a_planted_symlink_is_not_written_through(tmp_path):
    out = OutputDir(tmp_path / "o").check()
    victim = tmp_path / "victim"
    victim.write_text("precious")
    os.symlink(victim, tmp_path / "o" / "metrics.json")
    with pytest.raises(OutputError, match="symbolic link"):
        out.write_text("metrics.json", "{}")
    assert victim.read_text() == "precious"


def test_a_failed_write_leaves_the_old_file_whole(tmp_path):
    out = OutputDir(tmp_path).check()
    out.write_text("a.json", "old")

    class Broken:
        def savefig(self, path, **kw):
            path.write_text("half")
            raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        out.save_figure(Broken(), "a.json")
    assert (tmp_path / "a.json").read_text() == "old"
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")] == []


def test_a_streamed_file_is_renamed_into_place_on_every_exit(tmp_path):
    out = OutputDir(tmp_path).check()
    with pytest.raises(KeyboardInterrupt):
        with out.streaming("run.h5") as temp:
            temp.write_text("partial")
            raise KeyboardInterrupt
    assert (tmp_path / "run.h5").read_text() == "partial"


def test_files_written_together_appear_together_or_not_at_all(tmp_path):
    out = OutputDir(tmp_path).check()
    out.write_text("metrics.json", "old")
    with pytest.raises(KeyboardInterrupt):
        with out.all_or_nothing():
            out.write_text("figure.png", "new")
            assert not (tmp_path / "figure.png").exists()  # not before the end
            raise KeyboardInterrupt
    assert sorted(p.name for p in tmp_path.iterdir()) == [".slung-output", "metrics.json"]
    assert (tmp_path / "metrics.json").read_text() == "old"
    with out.all_or_nothing():
        out.write_text("figure.png", "new")
        out.write_text("metrics.json", "new")
    assert (tmp_path / "metrics.json").read_text() == "new" and (tmp_path / "figure.png").exists()
    assert [p.name for p in out.written] == ["metrics.json", "figure.png", "metrics.json"]


def test_a_streamed_file_is_kept_even_if_the_command_then_fails(tmp_path):
    out = OutputDir(tmp_path).check()
    with pytest.raises(RuntimeError):
        with out.all_or_nothing():
            with out.streaming("run.h5") as temp:
                temp.write_text("streamed")
            raise RuntimeError
    assert (tmp_path / "run.h5").read_text() == "streamed"


def test_any_writer_gets_a_temporary_path_with_the_names_suffix(tmp_path):
    out = OutputDir(tmp_path).check()
    with out.writing("a.png") as temp:
        assert temp.parent == tmp_path and temp.suffix == ".png" and temp.name != "a.png"
        temp.write_bytes(b"png")
    assert (tmp_path / "a.png").read_bytes() == b"png"


def test_os_errors_and_bad_paths_become_output_errors(tmp_path, monkeypatch):
    with pytest.raises(OutputError, match="bad"):
        OutputDir(tmp_path / "bad\0name").check()
    out = OutputDir(tmp_path / "o").check()
    os.symlink(tmp_path / "elsewhere", tmp_path / "o" / "report.md")
    with pytest.raises(OutputError, match="symbolic link"):
        OutputDir(tmp_path / "o").check(["metrics.json", "report.md"])

    def disk_full(self, data):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(type(tmp_path), "write_bytes", disk_full)
    with pytest.raises(OutputError, match=r"a\.json: cannot write \(No space left on device\)"):
        out.write_text("a.json", "{}")
    assert [p.name for p in (tmp_path / "o").iterdir() if p.suffix != ".md"] == [".slung-output"]
