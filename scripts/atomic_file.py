# Atomic text writes for the result scripts: a reader (or a crash) never sees a half-written file.
import os


def write_atomic(path, text):
    """Writes `text` to `path` through a temporary file beside it, fsync and a rename."""
    tmp = f"{path}.tmp-{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
