"""Editors complete missions from the schema: ``yaml-language-server`` (VS Code's YAML
extension) driven over stdio with a mission that names the checked-in schema.

The server is installed with npm into pytest's cache folder (``.pytest_cache``) on first use;
the test is skipped, with the reason, where Node.js or npm is missing or the install fails.
"""

from __future__ import annotations

import json
import os
import select
import shutil
import subprocess
import time
from pathlib import Path
from typing import Any

import pytest

from tests.conftest import npm_install

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "docs/schema/mission.schema.json"
PACKAGE = "yaml-language-server@1"
INSTALL_TIMEOUT_S = 240
TALK_TIMEOUT_S = 60


@pytest.fixture(scope="module")
def server_js(request) -> Path:
    folder = Path(request.config.cache.mkdir("yaml-language-server"))
    script = folder / "node_modules/yaml-language-server/bin/yaml-language-server"
    why_not = npm_install(folder, [PACKAGE], script, INSTALL_TIMEOUT_S)
    if why_not:
        pytest.skip(why_not)
    return script


class Client:
    """A minimal LSP client over a subprocess's stdio (Content-Length framed JSON-RPC)."""

    def __init__(self, argv: list[str]):
        self.proc = subprocess.Popen(
            argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL
        )
        self.buffer = b""
        self.next_id = 0
        self.deadline = time.monotonic() + TALK_TIMEOUT_S

    def send(self, message: dict[str, Any]) -> None:
        body = json.dumps({"jsonrpc": "2.0", **message}).encode()
        assert self.proc.stdin is not None
        self.proc.stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
        self.proc.stdin.flush()

    def request(self, method: str, params: Any) -> Any:
        self.next_id += 1
        wanted = self.next_id
        self.send({"id": wanted, "method": method, "params": params})
        while True:
            message = self._read()
            if "method" in message and "id" in message:  # the server asks us something
                self._answer(message)
            elif message.get("id") == wanted:
                assert "error" not in message, message
                return message.get("result")

    def notify(self, method: str, params: Any) -> None:
        self.send({"method": method, "params": params})

    def _answer(self, message: dict[str, Any]) -> None:
        result: Any = None
        if message["method"] == "workspace/configuration":
            settings = {"validate": True, "completion": True, "hover": True, "schemas": {}}
            result = [settings for _ in message["params"]["items"]]
        self.send({"id": message["id"], "result": result})

    def _read(self) -> dict[str, Any]:
        assert self.proc.stdout is not None
        fd = self.proc.stdout.fileno()
        while True:
            head, sep, rest = self.buffer.partition(b"\r\n\r\n")
            if sep:
                length = int(
                    next(
                        line.split(b":")[1]
                        for line in head.split(b"\r\n")
                        if line.lower().startswith(b"content-length")
                    )
                )
                if len(rest) >= length:
                    self.buffer = rest[length:]
                    return json.loads(rest[:length])
            left = self.deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("yaml-language-server did not answer in time")
            ready, _, _ = select.select([fd], [], [], left)
            if ready:
                chunk = os.read(fd, 65536)
                if not chunk:
                    raise EOFError("yaml-language-server exited")
                self.buffer += chunk

    def close(self) -> None:
        try:
            self.request("shutdown", None)
            self.notify("exit", None)
            self.proc.wait(timeout=5)
        except (OSError, TimeoutError, EOFError, subprocess.TimeoutExpired):
            pass
        finally:
            if self.proc.poll() is None:
                self.proc.kill()
                self.proc.wait()


def _labels(result: Any) -> set[str]:
    items = result["items"] if isinstance(result, dict) else result
    return {item["label"] for item in items or ()}


def test_completion_offers_node_types_from_the_schema(server_js, tmp_path):
    mission = tmp_path / "mission.yaml"
    text = (
        f"# yaml-language-server: $schema={SCHEMA.as_uri()}\n"
        "mission: completion\n"
        "tree:\n"
        "  sequence:\n"
        "    - dock\n"
        "    - \n"
    )
    mission.write_text(text)
    client = Client([shutil.which("node") or "node", str(server_js), "--stdio"])
    try:
        client.request(
            "initialize",
            {
                "processId": os.getpid(),
                "rootUri": tmp_path.as_uri(),
                "capabilities": {
                    "workspace": {"configuration": True},
                    "textDocument": {"completion": {"completionItem": {"snippetSupport": True}}},
                },
            },
        )
        client.notify("initialized", {})
        client.notify(
            "workspace/didChangeConfiguration",
            {"settings": {"yaml": {"validate": True, "completion": True, "schemas": {}}}},
        )
        uri = mission.as_uri()
        client.notify(
            "textDocument/didOpen",
            {"textDocument": {"uri": uri, "languageId": "yaml", "version": 1, "text": text}},
        )
        in_list = client.request(
            "textDocument/completion",
            {"textDocument": {"uri": uri}, "position": {"line": 5, "character": 6}},
        )
        top = client.request(
            "textDocument/completion",
            {"textDocument": {"uri": uri}, "position": {"line": 1, "character": 0}},
        )
    finally:
        client.close()
    nodes = _labels(in_list)
    assert {"dock", "cruise", "estop_guard", "random_direction"} <= nodes, sorted(nodes)
    assert {"sequence", "selector", "repeat", "guard"} <= nodes, sorted(nodes)
    assert {"limits", "define", "include", "world"} <= _labels(top)
