import stat

from delta_bt.files import write_bytes_atomic, write_text_atomic


def test_atomic_writes_replace_the_file_and_keep_its_permissions(tmp_path):
    new = write_text_atomic(tmp_path / "sub" / "a.txt", "one")
    assert new.read_text() == "one" and stat.S_IMODE(new.stat().st_mode) == 0o644
    new.chmod(0o600)
    write_bytes_atomic(new, b"two")
    assert new.read_bytes() == b"two" and stat.S_IMODE(new.stat().st_mode) == 0o600
    assert [p.name for p in new.parent.iterdir()] == ["a.txt"]  # no temporary file left
