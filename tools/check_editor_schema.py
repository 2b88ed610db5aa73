"""Offline check (not in CI): what an editor shows with docs/problem.schema.json.

Drives the Red Hat YAML language server (the one behind VS Code's YAML extension and most
editors' YAML support) over stdio, the way an editor does: it opens problems/xv15.yaml and
every file of tests/bad_problems/ (copied into a temporary folder, each with the modeline
``# yaml-language-server: $schema=../docs/problem.schema.json``) and prints the diagnostics
it publishes, then compares them with the tables of tests/test_schema.py: the shipped file
and the cross-field cases must have none, the SCHEMA_TELLS and NOT_A_DOCUMENT cases some
(an empty file excepted: the server skips it).

    npm install --prefix /tmp/yls yaml-language-server@1.25.0
    python tools/check_editor_schema.py /tmp/yls/node_modules/.bin/yaml-language-server
"""

from __future__ import annotations

import json
import queue
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
MODELINE = "# yaml-language-server: $schema=../docs/problem.schema.json\n"


def _send(proc, message: dict) -> None:
    body = json.dumps(message).encode()
    proc.stdin.write(f"Content-Length: {len(body)}\r\n\r\n".encode() + body)
    proc.stdin.flush()


def _read(proc, inbox: queue.Queue) -> None:
    while True:
        header = b""
        while not header.endswith(b"\r\n\r\n"):
            byte = proc.stdout.read(1)
            if not byte:
                return
            header += byte
        length = next(int(line.split(":")[1]) for line in header.decode().split("\r\n")
                      if line.lower().startswith("content-length"))
        inbox.put(json.loads(proc.stdout.read(length)))


def diagnostics(server: str, files: list[Path], quiet_seconds: float = 3.0) -> dict:
    """{file name: [(line, message), ...]} as the server publishes them (the last set of
    each file, once the server has been quiet for ``quiet_seconds``)."""
    proc = subprocess.Popen([server, "--stdio"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL)
    inbox: queue.Queue = queue.Queue()
    threading.Thread(target=_read, args=(proc, inbox), daemon=True).start()
    _send(proc, {"jsonrpc": "2.0", "id": 1, "method": "initialize", "params": {
        "processId": None, "rootUri": files[0].parent.as_uri(),
        "capabilities": {"textDocument": {"publishDiagnostics": {}}}}})
    _send(proc, {"jsonrpc": "2.0", "method": "initialized", "params": {}})
    _send(proc, {"jsonrpc": "2.0", "method": "workspace/didChangeConfiguration", "params": {
        "settings": {"yaml": {"validate": True, "schemaStore": {"enable": False}}}}})
    for path in files:
        _send(proc, {"jsonrpc": "2.0", "method": "textDocument/didOpen", "params": {
            "textDocument": {"uri": path.as_uri(), "languageId": "yaml", "version": 1,
                             "text": path.read_text()}}})
    found: dict = {}
    deadline = time.time() + 120
    while time.time() < deadline:
        try:
            message = inbox.get(timeout=0.5)
        except queue.Empty:
            continue
        if "id" in message and "method" in message:  # a request of the server: answer it
            items = message.get("params", {}).get("items", [])
            _send(proc, {"jsonrpc": "2.0", "id": message["id"],
                         "result": [{"validate": True}] * len(items) if items else None})
        if message.get("method") == "textDocument/publishDiagnostics":
            name = Path(message["params"]["uri"]).name
            found[name] = [(d["range"]["start"]["line"] + 1, d["message"])
                           for d in message["params"]["diagnostics"]]
            deadline = min(deadline, time.time() + quiet_seconds)
    proc.kill()
    return found


def main(argv: list[str]) -> int:
    from test_schema import CROSS_FIELD, NOT_A_DOCUMENT, SCHEMA_TELLS

    server = argv[0] if argv else "yaml-language-server"
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "problems"
        folder.mkdir()
        (Path(tmp) / "docs").mkdir()
        shutil.copy(ROOT / "docs" / "problem.schema.json", Path(tmp) / "docs")
        shutil.copy(ROOT / "problems" / "xv15.yaml", folder)  # has the modeline itself
        for path in sorted((ROOT / "tests" / "bad_problems").glob("bad_*.yaml")):
            (folder / path.name).write_text(MODELINE + path.read_text())
        found = diagnostics(server, sorted(folder.glob("*.yaml")))
    wrong = []
    for name, shown in sorted(found.items()):
        flagged = bool(shown)
        expected = name in SCHEMA_TELLS or name in NOT_A_DOCUMENT
        if name == "bad_44_empty_file.yaml":
            expected = flagged  # an empty document: the server shows nothing
        mark = "" if flagged == expected else "   <-- not as tests/test_schema.py says"
        if mark:
            wrong.append(name)
        reason = f" (cross-field: {CROSS_FIELD[name]})" if name in CROSS_FIELD else ""
        print(f"{name}: {shown[0][1][:70] + f' (line {shown[0][0]})' if shown else 'clean'}"
              f"{reason}{mark}")
    missing = 1 + len(SCHEMA_TELLS) + len(CROSS_FIELD) + len(NOT_A_DOCUMENT) - len(found)
    print(f"{len(found)} files, {len(wrong)} not as expected, {missing} without diagnostics")
    return 1 if wrong or missing else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
