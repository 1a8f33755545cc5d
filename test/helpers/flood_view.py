"""A hostile viewer for benchmarks: connects to the live view on PORT (a node started with
foxglove_client_publish true), advertises Joy on /toggles and floods it at RATE messages a second
for SECONDS with the mix of flood_toggles.py (the right toggle at VALUE, padded as it pads them),
then prints how many it sent.

usage: flood_view.py PORT RATE SECONDS VALUE [EXTRA_AXES BUTTONS FRAME_ID_CHARS]
"""
import asyncio
import json
import struct
import sys

from rclpy.serialization import serialize_message
from websockets.asyncio.client import connect

from flood_toggles import flood_messages  # the DDS flood's mix (this script's directory is on the path)
from parafoil_sim_ros.bags.schema import schema_text

CLIENT_MESSAGE_DATA = 0x01


async def flood(port, rate, seconds, value, padding):
    mix = [serialize_message(message) for message in flood_messages(value, *padding)]
    async with connect(f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1"], max_size=None) as websocket:
        await websocket.send(json.dumps({"op": "advertise", "channels": [
            {"id": 7, "topic": "/toggles", "encoding": "cdr", "schemaName": "sensor_msgs/msg/Joy",
             "schema": schema_text("sensor_msgs/msg/Joy"), "schemaEncoding": "ros2msg"}]}))
        loop = asyncio.get_running_loop()
        start, sent = loop.time(), 0
        while (now := loop.time()) < start + seconds:
            while sent < int((now - start) * rate):
                await websocket.send(struct.pack("<BI", CLIENT_MESSAGE_DATA, 7) + mix[sent % len(mix)])
                sent += 1
            await asyncio.sleep(0.001)
        return sent


def main():
    port, rate, seconds, value = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
    print(asyncio.run(flood(port, rate, seconds, value, [int(v) for v in sys.argv[5:8]])), flush=True)


if __name__ == "__main__":
    main()
