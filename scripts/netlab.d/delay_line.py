#!/usr/bin/env python3
# A delay line for scripts/netlab (this kernel has no netem): forwards every Ethernet frame
# between two interfaces of its namespace, MS milliseconds late in each direction, in
# order. veth leaves TCP and UDP checksums to the "hardware", and a frame re-sent from a
# packet socket no longer carries that promise, so the checksums are completed here.
# Usage: delay_line.py IFACE_A IFACE_B MS
import array
import collections
import select
import socket
import struct
import sys
import time

ETH_P_ALL = 3


def open_raw(ifname):
    s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
    s.bind((ifname, 0))
    s.setblocking(False)
    return s


def checksum(data):
    if len(data) % 2:
        data += b"\0"
    total = sum(array.array("H", data))
    while total >> 16:
        total = (total & 0xFFFF) + (total >> 16)
    return ~total & 0xFFFF


def completed(frame):
    """The frame with its IPv4 TCP or UDP checksum filled in (others as they are)."""
    if len(frame) < 34 or frame[12:14] != b"\x08\x00":
        return frame
    header = (frame[14] & 15) * 4
    protocol = frame[23]
    total = struct.unpack("!H", frame[16:18])[0]
    start, end = 14 + header, 14 + total
    segment = bytearray(frame[start:end])
    if protocol == 6 and len(segment) >= 20:
        at = 16
    elif protocol == 17 and len(segment) >= 8:
        at = 6
    else:
        return frame
    segment[at:at + 2] = b"\0\0"
    pseudo = frame[26:34] + struct.pack("!BBH", 0, protocol, len(segment))
    value = checksum(bytes(pseudo) + bytes(segment))
    if protocol == 17 and value == 0:
        value = 0xFFFF
    segment[at:at + 2] = struct.pack("=H", value)
    return frame[:start] + bytes(segment) + frame[end:]


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: delay_line.py IFACE_A IFACE_B MS")
    a, b = open_raw(sys.argv[1]), open_raw(sys.argv[2])
    delay = float(sys.argv[3]) / 1000.0
    other = {a: b, b: a}
    waiting = {a: collections.deque(), b: collections.deque()}  # (due, frame) to send out of that socket
    while True:
        due = [q[0][0] for q in waiting.values() if q]
        timeout = max(0.0, min(due) - time.monotonic()) if due else 1.0
        readable, _, _ = select.select([a, b], [], [], timeout)
        now = time.monotonic()
        for s in readable:
            while True:
                try:
                    frame, address = s.recvfrom(65536)
                except BlockingIOError:
                    break
                if address[2] != socket.PACKET_OUTGOING:  # our own sends show up too
                    waiting[other[s]].append((now + delay, completed(frame)))
        now = time.monotonic()
        for s, q in waiting.items():
            while q and q[0][0] <= now:
                try:
                    s.send(q.popleft()[1])
                except OSError as e:  # a full queue or a link down: the frame is lost, as on a wire
                    print(f"delay line: dropped a frame: {e}", file=sys.stderr)


if __name__ == "__main__":
    main()
