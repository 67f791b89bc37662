"""A small GameCube disc image (ISO) writer for the Disc tests, the same layout as
`test_support::disc::gamecube_iso`: disc header (id, title, magic), boot block with the DOL
and file system table (FST) offsets, an empty apploader, a one-section DOL, the FST, then each
file at a 32 KiB boundary."""

import struct

SECTOR = 0x8000
GCN_MAGIC = bytes([0xC2, 0x33, 0x9F, 0x3D])
APPLOADER = 0x2440
DOL = 0x2460
DOL_SIZE = 0x120


def _tree(files):
    """{name: bytes | subtree} from (path, bytes) pairs, in the order given."""
    root = {}
    for path, data in files:
        *dirs, name = path.split("/")
        node = root
        for d in dirs:
            node = node.setdefault(d, {})
        node[name] = data
    return root


def _count(node):
    return sum(1 + (_count(v) if isinstance(v, dict) else 0) for v in node.values())


def gamecube_iso(game_id, title, files):
    """The image's bytes: `files` are (path with "/" between folders, bytes) pairs."""
    root = _tree(files)
    nodes = [[0x0100_0000, 0, 1 + _count(root)]]
    strings = bytearray()
    data = []  # (node index, bytes)

    def name(n):
        at = len(strings)
        strings.extend(n.encode() + b"\0")
        return at

    def walk(node, parent):
        # Files first, then each folder (its entry, then its contents).
        for n, v in node.items():
            if not isinstance(v, dict):
                data.append((len(nodes), v))
                nodes.append([name(n), 0, len(v)])
        for n, v in node.items():
            if isinstance(v, dict):
                me = len(nodes)
                nodes.append([0x0100_0000 | name(n), parent, me + 1 + _count(v)])
                walk(v, me)

    walk(root, 0)
    fst_offset = DOL + DOL_SIZE
    fst_size = len(nodes) * 12 + len(strings)
    align = lambda n: -(-n // SECTOR) * SECTOR  # noqa: E731
    at = align(fst_offset + fst_size)
    offsets = []
    for i, blob in data:
        nodes[i][1] = at
        offsets.append(at)
        at = align(at + len(blob))
    iso = bytearray(max(at, SECTOR))
    iso[: len(game_id[:6])] = game_id[:6].encode()
    iso[0x1C:0x20] = GCN_MAGIC
    iso[0x20 : 0x20 + len(title)] = title.encode()
    struct.pack_into(">4I", iso, 0x420, DOL, fst_offset, fst_size, fst_size)
    iso[APPLOADER : APPLOADER + 10] = b"2004/11/15"
    struct.pack_into(">I", iso, DOL, 0x100)
    struct.pack_into(">I", iso, DOL + 0x48, 0x8000_3100)
    struct.pack_into(">I", iso, DOL + 0x90, 0x20)
    struct.pack_into(">I", iso, DOL + 0xE0, 0x8000_3100)
    p = fst_offset
    for n in nodes:
        struct.pack_into(">3I", iso, p, *n)
        p += 12
    iso[p : p + len(strings)] = strings
    for (_, blob), off in zip(data, offsets):
        iso[off : off + len(blob)] = blob
    return bytes(iso)
