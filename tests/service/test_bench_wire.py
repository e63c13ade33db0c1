"""The benches' bare HTTP client (``bench/wire.py``) against a real server: byte for byte what
httpx receives, kept connections, a server that closes, and the load generator driving it."""

import asyncio
import json

import httpx
import pytest

from bench.load import run_load
from bench.wire import AsyncWireClient, WireClient, WireError
from tests.localserver import serve

PROFILE = {"style": "careful", "n": 2, "seed": 5}


@pytest.fixture(scope="module")
def live(model_path):
    with serve(model_path) as (url, _):
        yield url


def test_wire_client_reads_what_httpx_reads(live):
    expected = httpx.post(f"{live}/v1/profiles", json=PROFILE, timeout=30)
    bad = httpx.post(f"{live}/v1/profiles", json={"n": 1}, timeout=30)
    with WireClient(live) as client:
        # The same kept connection for every request, the error answer included.
        answers = [client.post("/v1/profiles", PROFILE) for _ in range(3)]
        refused = client.post("/v1/profiles", {"n": 1})
        after = client.post("/v1/profiles", PROFILE)
    assert expected.status_code == 200 and bad.status_code == 422
    for status, content in [*answers, after]:
        assert status == 200
        assert content == expected.content
    assert refused == (422, bad.content)
    assert json.loads(after[1])["profiles"][0]["style"] == "careful"


def test_async_wire_client_reads_what_httpx_reads(live):
    expected = httpx.post(f"{live}/v1/profiles", json=PROFILE, timeout=30).content

    async def both():
        async with AsyncWireClient(live) as client:
            return [await client.post("/v1/profiles", PROFILE) for _ in range(2)]

    assert asyncio.run(both()) == [(200, expected), (200, expected)]


def test_wire_client_reports_a_connection_cut_mid_response():
    async def main():
        async def cut(reader, writer):  # a head promising 100 bytes, then the socket closed
            await reader.readuntil(b"\r\n\r\n")
            writer.write(b"HTTP/1.1 200 OK\r\nContent-Length: 100\r\n\r\npartial")
            await writer.drain()
            writer.close()

        server = await asyncio.start_server(cut, "127.0.0.1", 0)
        port = server.sockets[0].getsockname()[1]
        async with server:
            def sync_post():
                with WireClient(f"http://127.0.0.1:{port}") as client:
                    client.post("/x", {})
            with pytest.raises(WireError, match="closed the connection mid-response"):
                await asyncio.to_thread(sync_post)
            async with AsyncWireClient(f"http://127.0.0.1:{port}") as client:
                with pytest.raises(WireError, match="closed the connection mid-response"):
                    await client.post("/x", {})

    asyncio.run(main())


def test_wire_client_reconnects_when_the_server_closes_after_a_response():
    async def main():
        opened = 0

        async def once(reader, writer):  # one answer per connection, then closed
            nonlocal opened
            opened += 1
            await reader.readuntil(b"\r\n\r\n")
            await reader.readexactly(2)  # the body, {}
            writer.write(b"HTTP/1.1 200 OK\r\nContent-Length: 2\r\nConnection: close\r\n\r\nok")
            await writer.drain()
            writer.close()

        server = await asyncio.start_server(once, "127.0.0.1", 0)
        url = f"http://127.0.0.1:{server.sockets[0].getsockname()[1]}"
        async with server:
            def sync_posts():
                with WireClient(url) as client:
                    return [client.post("/x", {}) for _ in range(2)]
            assert await asyncio.to_thread(sync_posts) == [(200, b"ok")] * 2
            async with AsyncWireClient(url) as client:
                assert [await client.post("/x", {}) for _ in range(2)] == [(200, b"ok")] * 2
        return opened

    assert asyncio.run(main()) == 4  # a new connection for every request


def test_load_generator_counts_wire_requests(live):
    result = asyncio.run(run_load(live, 2, 1.5, body=PROFILE, path="/v1/profiles",
                                  client="wire"))
    assert result["errors"] == 0
    assert result["statuses"]["200"] == result["requests"] > 0
    with pytest.raises(ValueError, match="client"):
        asyncio.run(run_load(live, 1, 0.1, client="curl"))
