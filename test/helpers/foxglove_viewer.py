"""A Foxglove viewer for the node benchmark: connects to the live view, subscribes to the channels
a layout shows (as the Foxglove app does: a panel subscribes to what it draws), or to every channel,
and counts what arrives until SIGINT or SIGTERM, then prints {"messages": N, "bytes": B, "topics": [...]}.

usage: foxglove_viewer.py PORT [LAYOUT.json [NAMESPACE]]

With NAMESPACE (a node started with -r __ns:=NAMESPACE), the layout's topics are looked for under
it as well, as its relative topics are.
"""
import asyncio
import json
import signal
import sys
from pathlib import Path

from websockets.asyncio.client import connect

SUBPROTOCOL = "foxglove.sdk.v1"


def layout_topics(layout_path):
    """The topics a classic-format layout's panels draw (as the viewer subscribes): plot series,
    the diagnostics panel's topic, the 3D panel's topics and, for its followed frame, /tf."""
    topics = {"/tf"}
    for config in json.loads(Path(layout_path).read_text())["configById"].values():
        topics.update(path["value"].split(".")[0] for path in config.get("paths", []))
        topics.update(config.get("topics", {}))
        if "topicToRender" in config:
            topics.add(config["topicToRender"])
    return topics


async def watch(port, stop, wanted):
    counts = {"messages": 0, "bytes": 0, "topics": []}
    async with connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL], max_size=None) as websocket:
        subscribed = 0
        while not stop.is_set():
            try:
                frame = await asyncio.wait_for(websocket.recv(), timeout=0.2)
            except asyncio.TimeoutError:
                continue
            if isinstance(frame, str):
                message = json.loads(frame)
                if message["op"] == "advertise":
                    channels = [c for c in message["channels"] if wanted is None or c["topic"] in wanted]
                    counts["topics"] += sorted(c["topic"] for c in channels)
                    subscriptions = [{"id": subscribed + i, "channelId": c["id"]} for i, c in enumerate(channels)]
                    subscribed += len(subscriptions)
                    await websocket.send(json.dumps({"op": "subscribe", "subscriptions": subscriptions}))
            else:
                counts["messages"] += 1
                counts["bytes"] += len(frame)
    return counts


def main():
    port = int(sys.argv[1])
    wanted = layout_topics(sys.argv[2]) if len(sys.argv) > 2 else None
    if wanted is not None and len(sys.argv) > 3:
        wanted |= {sys.argv[3] + topic for topic in wanted}
    loop = asyncio.new_event_loop()
    stop = asyncio.Event()
    for signum in (signal.SIGINT, signal.SIGTERM):
        loop.add_signal_handler(signum, stop.set)
    print(json.dumps(loop.run_until_complete(watch(port, stop, wanted))), flush=True)


if __name__ == "__main__":
    main()
