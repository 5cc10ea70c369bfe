#!/ usr / bin / env python3
""
    "Writes the small fixtures of the feature tests (run from this directory; Python 3 only).

    l_tool_normals.pcd an L -
    shaped tool surface in the hand frame(480 points, exact face normals)
    : handle x 0..0.02,
y - 0.08..0 m;
foot x 0..0.08, y - 0.08.. - 0.06;
z - 0.01..0.01;
                    5 mm grid at cell centres on every face (the L of test_omsegi.cpp)
l_tool.ply          the same points without normals (ASCII PLY)
with_nan.pcd        20 points of a plane, 2 of them NaN
one_point.pcd       one point (0.1, -0.2, 0)
all_nan.pcd         3 points, all NaN
empty.pcd           a header with 0 points
rectangle.png       200 x 100, a 121 x 41 pixel rectangle (contour polygon 120 x 40)
bar.png             200 x 200, a bar from the hand (40, 100) to the tooltip (160, 100), 7 px tall
black.png           32 x 32, all background
"""
import struct
import zlib
from fractions import Fraction as F

U = F(1, 100)  # 1 cm
S = F(1, 2) * U  # 5 mm


def face(axis, at, sign, a0, a1, b0, b1):
    """Cell-centre grid on an axis-aligned rectangle; the other axes are (axis+1)%3, (axis+2)%3."""
    pts = []
    a = a0 + S / 2
    while a < a1:
        b = b0 + S / 2
        while b < b1:
            p = [F(0)] * 3
            p[axis] = at
            p[(axis + 1) % 3] = a
            p[(axis + 2) % 3] = b
            n = [0, 0, 0]
            n[axis] = sign
            pts.append((p, n))
            b += S
        a += S
    return pts


def l_tool():
    u = U
    pts = []
    pts += face(0, F(0), -1, -8 * u, F(0), -u, u)
    pts += face(1, F(0), 1, -u, u, F(0), 2 * u)
    pts += face(0, 2 * u, 1, -6 * u, F(0), -u, u)
    pts += face(1, -6 * u, 1, -u, u, 2 * u, 8 * u)
    pts += face(0, 8 * u, 1, -8 * u, -6 * u, -u, u)
    pts += face(1, -8 * u, -1, -u, u, F(0), 8 * u)
    for z in (-u, u):
        s = 1 if z > 0 else -1
        pts += face(2, z, s, F(0), 2 * u, -8 * u, F(0))
        pts += face(2, z, s, 2 * u, 8 * u, -8 * u, -6 * u)
    assert len(pts) == 480
    return pts


def num(v):
    return "nan" if v is None else format(float(v), ".9g")


def write_pcd(path, rows, normals):
    fields = "x y z normal_x normal_y normal_z" if normals else "x y z"
    k = 6 if normals else 3
    with open(path, "w") as f:
        f.write("# .PCD v0.7 - affordflow feature test fixture\nVERSION 0.7\n")
        f.write(f"FIELDS {fields}\nSIZE {' '.join(['4'] * k)}\nTYPE {' '.join(['F'] * k)}\n")
        f.write(f"COUNT {' '.join(['1'] * k)}\nWIDTH {len(rows)}\nHEIGHT 1\n")
        f.write(f"VIEWPOINT 0 0 0 1 0 0 0\nPOINTS {len(rows)}\nDATA ascii\n")
        for r in rows:
            f.write(" ".join(num(v) for v in r) + "\n")


def write_ply(path, rows):
    with open(path, "w") as f:
        f.write("ply\nformat ascii 1.0\ncomment affordflow feature test fixture\n")
        f.write(f"element vertex {len(rows)}\nproperty float x\nproperty float y\n")
        f.write("property float z\nend_header\n")
        for r in rows:
            f.write(" ".join(num(v) for v in r) + "\n")


def write_png(path, width, height, pixel):
    raw = b"".join(b"\x00" + bytes(pixel(x, y) for x in range(width)) for y in range(height))

    def chunk(kind, data):
        c = kind + data
        return struct.pack(">I", len(data)) + c + struct.pack(">I", zlib.crc32(c) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(raw, 9)))
        f.write(chunk(b"IEND", b""))


def main():
    pts = l_tool()
    write_pcd("l_tool_normals.pcd", [p + n for p, n in pts], True)
    write_ply("l_tool.ply", [p for p, _ in pts])
    plane = [[F(i % 5, 100), F(-(i // 5), 100), F(1, 10)] for i in range(20)]
    plane[3][0] = None
    plane[11][2] = None
    write_pcd("with_nan.pcd", plane, False)
    write_pcd("one_point.pcd", [[F(1, 10), F(-2, 10), F(0)]], False)
    write_pcd("all_nan.pcd", [[None, 0, 0], [0, None, 0], [0, 0, None]], False)
    write_pcd("empty.pcd", [], False)
    write_png("rectangle.png", 200, 100, lambda x, y: 255 if 30 <= x <= 150 and 20 <= y <= 60 else 0)
    write_png("bar.png", 200, 200, lambda x, y: 255 if 40 <= x <= 160 and 97 <= y <= 103 else 0)
    write_png("black.png", 32, 32, lambda x, y: 0)


if __name__ == "__main__":
    main()
