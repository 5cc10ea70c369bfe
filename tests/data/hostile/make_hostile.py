#!/usr/bin/env python3
"""Writes the hostile input files of tests/data/hostile/<reader>/: small files that lie about
what they hold (headers promising more than the file has, lengths past the end, counts that
overflow, loops, paths out of their directory) or are plainly broken. Every reader must reject
each with a clear error within 1 s and 100 MB (the HostileFiles tests), and the fuzz targets
start from them. Deterministic: running it again writes the same bytes.

Usage: tests/data/hostile/make_hostile.py   (from anywhere; rewrites the reader folders)
Files named found_* are fuzzers' reproducers, kept as found (this script leaves them alone).
The MCAP cases start from mcap/seed_ticks.mcap, a valid recording affordflow wrote (12 Record
messages in 3 zstd chunks, with summary), kept in the folder.
"""
import json
import os
import shutil
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def put(reader, name, data):
    path = os.path.join(HERE, reader, name)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def clean(reader, keep=()):
    d = os.path.join(HERE, reader)
    if not os.path.isdir(d):
        return
    for n in os.listdir(d):
        if n in keep or n.startswith("found_"):  # fuzzers' reproducers, kept as they were found
            continue
        p = os.path.join(d, n)
        shutil.rmtree(p) if os.path.isdir(p) else os.remove(p)


PCD_HEAD = ("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
            "WIDTH {w}\nHEIGHT {h}\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA {data}\n")


def pcd():
    clean("pcd")
    put("pcd", "ascii_promises_1e9.pcd", PCD_HEAD.format(w=10**9, h=1, n=10**9, data="ascii") + "0 0 0\n")
    put("pcd", "binary_truncated.pcd", PCD_HEAD.format(w=1000, h=1, n=1000, data="binary").encode() + b"\0" * 120)
    put("pcd", "width_height_overflow.pcd",
        PCD_HEAD.format(w=2**32 - 1, h=2**32 - 1, n=1, data="ascii") + "1 2 3\n")
    put("pcd", "negative_points.pcd", PCD_HEAD.format(w=-5, h=1, n=-5, data="ascii") + "1 2 3\n")
    put("pcd", "count_1e9.pcd",
        "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1000000000\n"
        "WIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA binary\n" + "\0" * 16)
    put("pcd", "size_zero.pcd",
        "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 0 0 0\nTYPE F F F\nCOUNT 1 1 1\n"
        "WIDTH 4\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA binary\n")
    # binary_compressed: the compressed and uncompressed sizes say 4 GB.
    put("pcd", "compressed_sizes_lie.pcd",
        PCD_HEAD.format(w=10, h=1, n=10, data="binary_compressed").encode()
        + struct.pack("<II", 0xFFFFFFF0, 0xFFFFFFF0) + b"\x1f" * 32)
    put("pcd", "no_xyz_fields.pcd",
        "# .PCD v0.7\nVERSION 0.7\nFIELDS a b\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\n"
        "WIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2\n")
    put("pcd", "no_data_line.pcd", PCD_HEAD.format(w=3, h=1, n=3, data="ascii").replace("DATA ascii\n", ""))
    put("pcd", "all_nan.pcd", PCD_HEAD.format(w=3, h=1, n=3, data="ascii") + "nan nan nan\n" * 3)
    put("pcd", "garbage.pcd", bytes(range(256)) * 4)
    put("pcd", "empty.pcd", b"")
    # Found by fuzz_pcd: an unknown DATA type passed the size check and PCL allocated 10^9
    # points; a count past 2^64 made the message's conversion undefined.
    put("pcd", "data_type_unknown.pcd", PCD_HEAD.format(w=10**9, h=1, n=10**9, data="aWIDTscii") + "0 0 0\n")
    # Found by fuzz_pcd: PCL matches keys by prefix ("FIELDSX") and sizes the cloud at POINTS.
    put("pcd", "prefix_keys_points_1e13.pcd",
        "# .PCD v0.7\nVERSION 0.7\nFIELDSX x y z\nSIZEX 4 4 4\nTYPEX F F F\nCOUNTX 1 1 1\n"
        "POINTSX 10000000000000\nDATAX ascii\n0 0 0\n")
    put("pcd", "fields_without_sizes.pcd", "# .PCD v0.7\nFIELDS T 0 0 0 1 0 0 0\nPOINTS 1000000000\nDATA ascii\n0 0 0\n")
    # Found by fuzz_pcd in CI: PCL reads key lines past DATA, so a second header after a bogus
    # DATA line sized the cloud at 10^9 points of 32 bytes.
    put("pcd", "keys_after_data.pcd", "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nDATA a.7\nPOINTS 10\n"
        "DATA binary\n# .PCD v0.7\nFIELDS T 0 0 0 1 0 0 0\nPOINTS 1000000000\nDATA ascii\n0 0 0\n")
    put("pcd", "points_after_data.pcd", PCD_HEAD.format(w=1, h=1, n=1, data="ascii") + "POINTS 1000000000\n0 0 0\n")
    put("pcd", "points_1e66.pcd", PCD_HEAD.format(w=10**66, h=1, n=10**66, data="ascii") + "0 0 0\n")


def ply():
    clean("ply")
    xyz = "property float x\nproperty float y\nproperty float z\n"
    put("ply", "binary_promises_1e9.ply",
        "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\n" + xyz + "end_header\n0123456789")
    put("ply", "ascii_promises_400.ply",
        "ply\nformat ascii 1.0\nelement vertex 400\n" + xyz + "end_header\n0 0 0\n")
    put("ply", "count_2_64.ply",
        "ply\nformat binary_little_endian 1.0\nelement vertex 18446744073709551615\n" + xyz + "end_header\n" + "\0" * 24)
    put("ply", "negative_count.ply", "ply\nformat ascii 1.0\nelement vertex -3\n" + xyz + "end_header\n1 2 3\n")
    put("ply", "faces_1e9.ply",
        "ply\nformat binary_little_endian 1.0\nelement vertex 1\n" + xyz
        + "element face 1000000000\nproperty list uchar int vertex_indices\nend_header\n" + "\0" * 12 + "\3")
    put("ply", "list_count_huge.ply",
        ("ply\nformat binary_little_endian 1.0\nelement vertex 1\n" + xyz
         + "element face 1\nproperty list uint int vertex_indices\nend_header\n").encode()
        + b"\0" * 12 + struct.pack("<I", 0xFFFFFFFF) + b"\0" * 8)
    put("ply", "unknown_format.ply", "ply\nformat binary_middle_endian 1.0\nelement vertex 1\n" + xyz + "end_header\n" + "\0" * 12)
    put("ply", "no_end_header.ply", "ply\nformat ascii 1.0\nelement vertex 1\n" + xyz + "1 2 3\n")
    put("ply", "big_endian_truncated.ply",
        "ply\nformat binary_big_endian 1.0\nelement vertex 100\n" + xyz + "end_header\n" + "\0" * 100)
    put("ply", "no_xyz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float q\nend_header\n1\n")
    put("ply", "not_ply.ply", "plyx\x00\xff\xfe" * 50)
    put("ply", "empty.ply", b"")
    # Found by fuzz_ply: PCL walks 2^64 elements of a header that never ends.
    put("ply", "no_end_header_2_64.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 18446744073709551615\npro_header\n" + "\0" * 24)
    # Found by fuzz_ply: PCL asserts, aborting the process, on a list property of the vertices.
    put("ply", "list_in_vertex.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1\n" + xyz
        + "property list uint int vertex_indices\nend_header\n" + "\0" * 32)


def png_chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def png(width, height, bit_depth=8, colour=0, idat=None, crc_ok=True):
    sig = b"\x89PNG\r\n\x1a\n"
    ihdr = struct.pack(">IIBBBBB", width, height, bit_depth, colour, 0, 0, 0)
    head = png_chunk(b"IHDR", ihdr)
    if not crc_ok:
        head = head[:-4] + b"\0\0\0\0"
    body = png_chunk(b"IDAT", idat if idat is not None else zlib.compress(b"\0" * 64))
    return sig + head + body + png_chunk(b"IEND", b"")


def image():
    clean("image")
    put("image", "png_100000x100000.png", png(100000, 100000))
    put("image", "png_65535x65535_16bit.png", png(65535, 65535, 16, 0))
    put("image", "png_30000x30000_rgba16.png", png(30000, 30000, 16, 6))
    put("image", "png_zero_width.png", png(0, 10))
    put("image", "png_bad_crc.png", png(4, 4, crc_ok=False))
    put("image", "png_truncated_after_ihdr.png", png(64, 64)[:33])
    # A zlib stream of 8 MB of zeros (8 KB of file) in a 16x16 image.
    put("image", "accept_png_idat_bomb.png", png(16, 16, idat=zlib.compress(b"\0" * (8 << 20), 9)))
    # JPEG: SOI, a baseline SOF0 of 65500 x 65500 x 3, then nothing.
    sof = b"\xff\xc0" + struct.pack(">HBHHB", 17, 8, 65500, 65500, 3) + b"\x01\x22\x00\x02\x11\x01\x03\x11\x01"
    put("image", "jpeg_65500x65500.jpg", b"\xff\xd8" + sof + b"\xff\xd9")
    put("image", "pgm_100000x100000.pgm", b"P5\n100000 100000\n65535\n" + b"\0" * 64)
    put("image", "ppm_negative.ppm", b"P6\n-4 4\n255\n" + b"\0" * 48)
    put("image", "not_an_image.png", b"hello, this is text\n" * 10)
    put("image", "empty.png", b"")
    # Found by fuzz_image: OpenCV reads by content, not extension; a PGM header of 100000 x 10000
    # 16-bit pixels in a ".png" made it allocate 2 GB.
    put("image", "pgm_in_png_100000x10000.png", b"P5\n100000 10000\n65535\n" + b"\0" * 64)
    # Found by fuzz_image: "P5#" is no PGM to OpenCV, which then took the file for DICOM ("DICM"
    # at 128) and GDCM allocated 4 GB.
    put("image", "dicom_behind_p5.png", b"P5#x\n1 1 255\n" + b"\0" * 114 + b"DICM\x02\x00\x00\x40" + b"\xc2" * 80)
    put("image", "tiff_40000x40000.tif", b"II*\0" + struct.pack("<I", 8) + struct.pack("<H", 3)
        + struct.pack("<HHII", 256, 4, 1, 40000) + struct.pack("<HHII", 257, 4, 1, 40000)
        + struct.pack("<HHII", 259, 3, 1, 1) + b"\0\0\0\0")
    # BMP with a 50000 x 50000 x 32-bit header and no pixels.
    bmp_info = struct.pack("<IiiHHIIiiII", 40, 50000, 50000, 1, 32, 0, 0, 2835, 2835, 0, 0)
    put("image", "bmp_50000x50000.bmp", b"BM" + struct.pack("<IHHI", 14 + 40, 0, 0, 54) + bmp_info)


def csv():
    clean("csv")
    put("csv", "empty.csv", b"")
    put("csv", "ragged.csv", "a,b,c\n1,2,3\n4,5\n6,7,8,9\n")
    put("csv", "unterminated_quote.csv", 'a,b\n"1,2\n3,4\n')
    put("csv", "nul_bytes.csv", b"a,b\n1,\0\n\0\0,2\n")
    put("csv", "duplicate_columns.csv", "a,a,b\n1,2,3\n")
    put("csv", "accept_header_only_no_newline.csv", "a" * 4096)
    put("csv", "cr_only.csv", "a,b\r1,2\r3,4\r")
    put("csv", "many_columns_ragged.csv", ",".join("c%d" % i for i in range(5000)) + "\n1,2\n")
    put("csv", "quote_in_field.csv", 'a,b\n1,x"y"z\n')
    put("csv", "invalid_utf8_header.csv", b"\xff\xfe\xfd,b\n1,2\n")
    put("csv", "header_only_blank_names.csv", ",,,\n1,2,3,4\n")


def json_tables():
    clean("json")
    put("json", "nested_20000.json", "[" * 20000 + "]" * 20000)
    put("json", "nested_objects_10000.json", '{"a":' * 10000 + "1" + "}" * 10000)
    put("json", "truncated.json", '[{"a": 1, "b": [1, 2')
    put("json", "not_array.json", '"just a string"')
    put("json", "rows_not_objects.json", "[1, 2, 3]")
    put("json", "huge_number.json", '[{"a": 1e999999}]')
    put("json", "invalid_utf8.json", b'[{"a": "\xff\xfe"}]')
    put("json", "nul.json", b'[{"a": 1}]\0')
    put("json", "keys_differ.json", '[{"a": 1}, {"b": 2}]')
    put("json", "empty.json", b"")
    put("json", "nested_value.json", '[{"a": {"b": [1, {"c": 2}]}}]')


def dataset():
    # Trials CSVs (read_dataset reads a single trials file as a dataset).
    clean("dataset")
    head = "tool,family,phi,delta,trial,BALAN_0,BALAN_1,eff_0,eff_1"
    put("dataset", "missing_tool_column.csv", "family,phi,delta,trial,BALAN_0,eff_0\nrake,0,0,0,1,0.1\n")
    put("dataset", "effect_not_a_number.csv", head + "\nrake1,rake,0,0,0,1,2,x,0.1\n")
    put("dataset", "nan_feature.csv", head + "\nrake1,rake,0,0,0,nan,2,0.1,0.1\n")
    put("dataset", "inf_effect.csv", head + "\nrake1,rake,0,0,0,1,2,inf,0.1\n")
    put("dataset", "no_effect_columns.csv", "tool,family,phi,delta,trial,BALAN_0\nrake1,rake,0,0,0,1\n")
    put("dataset", "header_only.csv", head + "\n")
    put("dataset", "empty.csv", b"")
    put("dataset", "eff_index_gap.csv", "tool,family,phi,delta,trial,BALAN_0,eff_0,eff_7\nrake1,rake,0,0,0,1,0.1,0.1\n")
    put("dataset", "eff_index_huge.csv", "tool,family,phi,delta,trial,BALAN_0,eff_999999999\nrake1,rake,0,0,0,1,0.1\n")
    put("dataset", "phi_text.csv", head + "\nrake1,rake,left,0,0,1,2,0.1,0.1\n")
    put("dataset", "ragged.csv", head + "\nrake1,rake,0,0,0,1,2,0.1\n")
    put("dataset", "not_csv.csv", bytes(range(256)))


def npy_bytes(header, data=b"", magic=b"\x93NUMPY", version=(1, 0), header_len=None):
    h = header.encode()
    pad = (64 - (len(magic) + 4 + len(h) + 1) % 64) % 64
    h = h + b" " * pad + b"\n"
    n = len(h) if header_len is None else header_len
    return magic + bytes(version) + struct.pack("<H", n) + h + data


def npy():
    clean("npy")
    put("npy", "shape_1e9x1000.npy", npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (1000000000, 1000), }", b"\0" * 64))
    put("npy", "shape_overflow.npy", npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (999999999999999, 999999999999999), }"))
    put("npy", "float32.npy", npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2), }", b"\0" * 16))
    put("npy", "fortran_order.npy", npy_bytes("{'descr': '<f8', 'fortran_order': True, 'shape': (2, 2), }", b"\0" * 32))
    put("npy", "header_len_past_end.npy", npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (1, 1), }", b"\0" * 8, header_len=60000))
    put("npy", "bad_magic.npy", npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (1, 1), }", b"\0" * 8, magic=b"\x93NUMPZ"))
    put("npy", "version_9.npy", npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (1, 1), }", b"\0" * 8, version=(9, 0)))
    put("npy", "negative_shape.npy", npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (-1, 2), }", b"\0" * 16))
    put("npy", "truncated_data.npy", npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (100, 100), }", b"\0" * 800))
    put("npy", "no_shape.npy", npy_bytes("{'descr': '<f8', 'fortran_order': False, }", b"\0" * 8))
    put("npy", "three_dims.npy", npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2, 2), }", b"\0" * 64))
    put("npy", "accept_nan_values.npy", npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (1, 2), }", struct.pack("<dd", float("nan"), 1.0)))
    put("npy", "empty.npy", b"")
    # Found by fuzz_npy: an empty array whose other dimension is 10^15 kept Eigen busy.
    put("npy", "empty_array_dim_1e15.npy", npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (0, 999999999999999), }"))


def model():
    # Each case is a model directory: seed_model (a model `affordflow learn --save-model` wrote:
    # som-grnn, 3 x 4 SOMs, 24 BALAN features, 240 trials) with model.json or an array changed.
    seed = os.path.join(HERE, "model", "seed_model")
    clean("model", keep=("seed_model",))
    base_json = open(os.path.join(seed, "model.json")).read()

    def case(name, mutate=None, raw_json=None, files=None):
        shutil.copytree(seed, os.path.join(HERE, "model", name))
        m = json.loads(base_json)
        if mutate:
            mutate(m)
        text = raw_json if raw_json is not None else json.dumps(m, indent=2, sort_keys=True)
        put("model", name + "/model.json", text)
        for fname, data in (files or {}).items():
            put("model", name + "/" + fname, data)

    def arrays(m):
        return m["arrays"]

    case("not_json", raw_json="{ this is not json")
    case("json_array", raw_json="[1, 2, 3]")
    case("wrong_format", lambda m: m.update(format="something-else"))
    case("version_99", lambda m: m.update(version=99))
    case("unknown_architecture", lambda m: m.update(architecture="transformer"))
    case("array_file_escapes", lambda m: arrays(m)["grnn_inputs"].update(file="../../npy/shape_1e9x1000.npy"))
    case("array_file_absolute", lambda m: arrays(m)["grnn_inputs"].update(file="/dev/zero"))
    case("array_shape_huge", lambda m: arrays(m)["tool_pose_som"].update(shape=[1000000000, 1000000]))
    case("som_lattice_huge", lambda m: m["som_grnn"]["tool_pose_som"].update(rows=1000000, cols=1000000))
    case("crc_mismatch", lambda m: arrays(m)["grnn_targets"].update(crc32=1))
    case("dim_mismatch", lambda m: m["features"].update(dim=999))
    case("npy_lies", files={"grnn_inputs.npy": npy_bytes(
        "{'descr': '<f8', 'fortran_order': False, 'shape': (5000000, 2), }", b"\0" * 80)})
    case("missing_array", lambda m: arrays(m).pop("affordance_som"))
    case("nan_sigma", raw_json=base_json.replace('"sigma": ', '"sigma": NaN, "was": '))
    case("action_values_empty", lambda m: m["action"].update(values=[]))
    case("tool_poses_not_list", lambda m: m.update(tool_poses={"a": 1}))


def mcap():
    seed = open(os.path.join(HERE, "mcap", "seed_ticks.mcap"), "rb").read()
    clean("mcap", keep=("seed_ticks.mcap",))
    n = len(seed)
    put("mcap", "truncated_half.mcap", seed[: n // 2])
    put("mcap", "truncated_in_header.mcap", seed[:12])
    put("mcap", "magic_only.mcap", seed[:8])
    put("mcap", "bad_magic.mcap", b"\x89MCAX0\r\n" + seed[8:])
    # The first record after the magic (the Header): its length field says 2^63.
    put("mcap", "header_length_2_63.mcap", seed[:9] + struct.pack("<Q", 1 << 63) + seed[17:])
    # Find the first Chunk record (opcode 0x06) and make it lie.
    off = 8
    chunk = None
    while off + 9 <= n:
        op, ln = seed[off], struct.unpack_from("<Q", seed, off + 1)[0]
        if op == 0x06:
            chunk = off
            break
        off += 9 + ln
    assert chunk is not None, "no chunk in the seed"
    body = chunk + 9
    # Chunk body: message_start_time u64, message_end_time u64, uncompressed_size u64, crc u32, ...
    put("mcap", "chunk_uncompressed_1tb.mcap", seed[: body + 16] + struct.pack("<Q", 1 << 40) + seed[body + 24:])
    put("mcap", "chunk_length_past_end.mcap", seed[: chunk + 1] + struct.pack("<Q", n * 10) + seed[chunk + 9:])
    flipped = bytearray(seed)
    for i in range(body + 40, min(body + 80, n)):
        flipped[i] ^= 0x5A
    put("mcap", "chunk_bytes_flipped.mcap", bytes(flipped))
    # Footer (last 8 magic + 29-byte record): summary_start points past the file.
    footer = n - 8 - 29
    assert seed[footer] == 0x02, "no footer where expected"
    put("mcap", "accept_summary_start_past_end.mcap", seed[: footer + 9] + struct.pack("<QQ", n * 7, 0) + seed[footer + 25:])
    put("mcap", "accept_summary_start_inside_header.mcap", seed[: footer + 9] + struct.pack("<QQ", 3, 0) + seed[footer + 25:])
    # A made-up file: header, then a record whose length is exactly the rest but claims a
    # schema with a 1 GB name.
    hdr = b"\x01" + struct.pack("<Q", 8) + struct.pack("<I", 0) + struct.pack("<I", 0)
    schema = b"\x03" + struct.pack("<Q", 2 + 4 + 8) + struct.pack("<H", 1) + struct.pack("<I", 1 << 30) + b"abcdefgh"
    put("mcap", "schema_name_1gb.mcap", b"\x89MCAP0\r\n" + hdr + schema + b"\x89MCAP0\r\n")
    # Records of an unknown opcode with a huge length, then the end.
    put("mcap", "unknown_opcode_huge.mcap", b"\x89MCAP0\r\n" + hdr + b"\x7f" + struct.pack("<Q", (1 << 64) - 1) + b"\0" * 16)
    put("mcap", "empty.mcap", b"")


def cdr():
    # Samples as they arrive off the wire or sit in a bag: the 4-byte encapsulation header
    # (CDR little endian: 00 01 00 00), then the message. Named TYPE.case.cdr, TYPE the port type.
    clean("cdr")
    le = b"\x00\x01\x00\x00"

    def s(text):  # CDR string: length with the NUL, bytes, NUL
        b = text.encode() + b"\0"
        return struct.pack("<I", len(b)) + b

    def align(buf, a):
        # alignment is relative to the start of the message (after the encapsulation header)
        pad = (-(len(buf) - 4)) % a
        return buf + b"\0" * pad

    def header(frame="hand", sec=1, nsec=2):
        return struct.pack("<iI", sec, nsec) + s(frame)

    # PointCloud2: header, height, width, fields[], is_bigendian, point_step, row_step, data[], is_dense
    def field(name, offset, datatype=7, count=1):
        return s(name) + b""  # the caller aligns

    def pc2(height, width, fields, point_step, row_step, data_len, data=b"", bigendian=0):
        b = le + header()
        b = align(b, 4) + struct.pack("<III", height, width, len(fields))
        for name, offset, datatype, count in fields:
            b = align(b, 4) + s(name)
            b = align(b, 4) + struct.pack("<I", offset) + struct.pack("<B", datatype)
            b = align(b, 4) + struct.pack("<I", count)
        b = b + struct.pack("<B", bigendian)
        b = align(b, 4) + struct.pack("<III", point_step, row_step, data_len) + data
        return b + b"\x01"

    xyz = [("x", 0, 7, 1), ("y", 4, 7, 1), ("z", 8, 7, 1)]
    put("cdr", "PointCloud.width_1e9.cdr", pc2(1, 10**9, xyz, 12, 12 * 10**9 & 0xFFFFFFFF, 24, b"\0" * 24))
    put("cdr", "PointCloud.data_length_4g.cdr", pc2(1, 2, xyz, 12, 24, 0xFFFFFFFF, b"\0" * 24))
    put("cdr", "PointCloud.point_step_0.cdr", pc2(1, 2, xyz, 0, 0, 24, b"\0" * 24))
    put("cdr", "PointCloud.field_past_point_step.cdr", pc2(1, 2, [("x", 0, 7, 1), ("y", 4, 7, 1), ("z", 100, 7, 1)], 12, 24, 24, b"\0" * 24))
    put("cdr", "PointCloud.fields_count_1e9.cdr", align(le + header(), 4) + struct.pack("<III", 1, 1, 10**9) + b"\0" * 16)
    put("cdr", "PointCloud.row_step_lies.cdr", pc2(4, 2, xyz, 12, 5, 24, b"\0" * 24))
    put("cdr", "PointCloud.unknown_datatype.cdr", pc2(1, 2, [("x", 0, 99, 1), ("y", 4, 7, 1), ("z", 8, 7, 1)], 12, 24, 24, b"\0" * 24))
    put("cdr", "PointCloud.frame_string_4g.cdr", le + struct.pack("<iI", 1, 2) + struct.pack("<I", 0xFFFFFFFF) + b"hand")
    put("cdr", "PointCloud.truncated.cdr", pc2(1, 2, xyz, 12, 24, 24, b"\0" * 24)[:40])

    # Image: header, height, width, encoding, is_bigendian, step, data[]
    def img(height, width, encoding, step, data_len, data=b""):
        b = le + header("camera")
        b = align(b, 4) + struct.pack("<II", height, width) + s(encoding)
        b = b + b"\0"
        b = align(b, 4) + struct.pack("<II", step, data_len) + data
        return b

    put("cdr", "Image.65535x65535_small_data.cdr", img(65535, 65535, "16UC1", 131070, 16, b"\0" * 16))
    put("cdr", "Image.step_too_small.cdr", img(4, 4, "16UC1", 2, 32, b"\0" * 32))
    put("cdr", "Image.unknown_encoding.cdr", img(2, 2, "yuv422_weird", 8, 16, b"\0" * 16))
    put("cdr", "Image.data_length_4g.cdr", img(2, 2, "mono8", 2, 0xFFFFFFFF, b"\0" * 4))
    put("cdr", "Image.step_times_height_overflow.cdr", img(0x10000, 0x10000, "mono8", 0x10000, 0, b""))

    # Record: header, then keys[] and values[] (strings) as the codec writes them; lengths lie.
    put("cdr", "Record.keys_count_1e9.cdr", align(le + header(), 4) + struct.pack("<I", 10**9) + s("a") + s("b"))
    put("cdr", "Record.string_past_end.cdr", align(le + header(), 4) + struct.pack("<I", 1) + struct.pack("<I", 1 << 20) + b"abc")
    # FeatureVector: header, descriptor, values[] (float64), names[]; the values say 2^28.
    put("cdr", "FeatureVector.values_2_28.cdr", align(align(le + header(), 4) + s("omsegi:BALAN"), 4) + struct.pack("<I", 1 << 28) + b"\0" * 64)
    # CameraInfo: header, height, width, distortion_model, d[], k[9], r[9], p[12], binning, roi
    def info(d_count, d, fixed):
        b = align(le + header("camera"), 4) + struct.pack("<II", 480, 640)
        b = align(b + s("plumb_bob"), 4) + struct.pack("<I", d_count)
        return align(b, 8) + d + fixed

    put("cdr", "CameraInfo.d_count_2g.cdr", info(0x7FFFFFFF, b"\0" * 64, b""))
    put("cdr", "CameraInfo.k_truncated.cdr", info(5, struct.pack("<5d", 0.1, 0.2, 0, 0, 0), struct.pack("<3d", 525, 0, 319.5)))
    put("cdr", "CameraInfo.size_1e9.cdr", align(le + header("camera"), 4) + struct.pack("<II", 10**9, 10**9) + s("") + struct.pack("<I", 0) + b"\0" * 272)
    put("cdr", "CameraView.garbage.cdr", le + bytes(range(256)) * 2)
    put("cdr", "CameraView.truncated.cdr", le + header("camera")[:6])
    put("cdr", "PointCloud.encapsulation_unknown.cdr", b"\x7f\x7f\x00\x00" + pc2(1, 1, xyz, 12, 12, 12, b"\0" * 12)[4:])
    put("cdr", "PointCloud.empty.cdr", b"")
    put("cdr", "Image.three_bytes.cdr", b"\x00\x01\x00")


def mesh():
    clean("mesh")
    put("mesh", "obj_index_out_of_range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 1000000000\n")
    put("mesh", "obj_negative_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -100\n")
    put("mesh", "obj_nan_vertices.obj", "v nan nan nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    put("mesh", "obj_no_faces_no_vertices.obj", "# nothing here\no empty\n")
    # Binary STL: 80-byte header, a triangle count of 2^32 - 1 and one triangle.
    put("mesh", "stl_count_4g.stl", b"\0" * 80 + struct.pack("<I", 0xFFFFFFFF) + b"\0" * 50)
    put("mesh", "stl_ascii_truncated.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0")
    put("mesh", "ply_faces_1e9.ply",
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1000000000\nproperty list uchar int vertex_indices\nend_header\n".encode() + b"\0" * 36 + b"\3" + b"\0" * 12)
    put("mesh", "off_1e9.off", "OFF\n1000000000 1000000000 0\n0 0 0\n")
    put("mesh", "x_garbage.x", "xof 0303txt 0032\nMesh {\n 1000000000;\n 0.0;0.0;0.0;;\n")
    put("mesh", "x_bad_header.x", "xof 9999zzz 0000\n" + "{" * 5000)
    put("mesh", "dae_entity.dae",
        '<?xml version="1.0"?>\n<!DOCTYPE lol [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">'
        '<!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;"><!ENTITY d "&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;">'
        '<!ENTITY e "&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;"><!ENTITY f "&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;">]>\n'
        '<COLLADA><asset><title>&f;&f;&f;&f;&f;&f;&f;&f;</title></asset></COLLADA>\n')
    put("mesh", "empty.obj", b"")
    # Found by fuzz_mesh: a NUL byte hid the count of a text .x file from the count check.
    put("mesh", "x_nul_hides_count.x", b"xof 0B\x003txt 0032\nMesh {\n 1000000000;\n 0.0;0.0;0.0;;\n")
    # Found by fuzz_mesh: assimp's PLY reader looped for a minute over a header without end_header.
    put("mesh", "ply_no_end_header.ply", "ply\nformat ascii 1.0\ncomment5 -0.06 -0.0075\n" + "0.0325 -0.06 -0.0075\n" * 300)
    put("mesh", "garbage.stl", bytes(range(256)) * 3)


def graph():
    clean("graph")
    put("graph", "billion_laughs.yaml",
        "a: &a [x, x, x, x, x, x, x, x, x, x]\nb: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a, *a]\n"
        "c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b, *b]\nd: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c, *c]\n"
        "e: &e [*d, *d, *d, *d, *d, *d, *d, *d, *d, *d]\nf: &f [*e, *e, *e, *e, *e, *e, *e, *e, *e, *e]\n"
        "g: &g [*f, *f, *f, *f, *f, *f, *f, *f, *f, *f]\nname: [*g, *g, *g, *g, *g, *g, *g, *g, *g]\n")
    put("graph", "nested_flow_20000.yaml", "name: x\nnodes: " + "[" * 20000 + "]" * 20000 + "\n")
    put("graph", "nested_block_600.yaml", "name: x\nnodes:\n" + "".join(" " * i + "a%d:\n" % i for i in range(600)))
    put("graph", "include_dev_zero.yaml", "name: x\ninclude:\n  - {file: /dev/zero, as: z}\nnodes: {}\n")
    put("graph", "include_self.yaml", "name: x\ninclude:\n  - {file: include_self.yaml, as: z}\nnodes: {}\n")
    put("graph", "tabs.yaml", "name: x\nnodes:\n\tsrc: {type: counter}\n")
    put("graph", "nul.yaml", b"name: x\0\nnodes: {}\n")
    put("graph", "invalid_utf8.yaml", b"name: \xff\xfe\nnodes: {}\n")
    put("graph", "not_a_map.yaml", "- just\n- a\n- list\n")
    put("graph", "param_substitution_loop.yaml",
        "name: x\nparams:\n  a: {default: '${b}'}\n  b: {default: '${a}'}\nnodes:\n  s: {type: counter, params: {count: '${a}'}}\n")
    put("graph", "huge_count.yaml", "name: x\nnodes:\n  s: {type: counter, params: {count: 99999999999999999999999}}\n")
    put("graph", "empty.yaml", b"")


if __name__ == "__main__":
    for f in (pcd, ply, image, csv, json_tables, dataset, npy, model, mcap, cdr, mesh, graph):
        f()
