#!/usr/bin/python3
"""Makes the samples in this folder (see README.md). Run once, by hand (it writes beside itself):

    /usr/bin/python3 make_samples.py

Needs numpy and oiiotool (Debian: python3-numpy, openimageio-tools). Every pixel value is
made here (no input files); the outputs are committed and no test runs this script.
"""
import os
import struct
import subprocess
import sys
import zlib

import numpy as np

# The Middlebury-layout samples: 16 x 12 pixels, 8-bit grey storing value = 3 x disparity
# (the 2006 third-size convention), 0 = unknown.
MB_WIDTH, MB_HEIGHT = 16, 12


def mb_layout_stored():
    """The stored 8-bit values: v(x, y) = 90 + 3 x + y, plus 30 (a nearer surface, 10 px more
    disparity) where x >= 10, and 0 (unknown) in the strip x = 8, 9, y < 6 (12 pixels, as an
    occlusion beside the step). Known values span 90..176, disparity v / 3 = 30..58.667 px."""
    y, x = np.mgrid[0:MB_HEIGHT, 0:MB_WIDTH]
    v = 90 + 3 * x + y + np.where(x >= 10, 30, 0)
    v[((x == 8) | (x == 9)) & (y < 6)] = 0
    return v.astype(np.uint8)


def mb_layout_colour():
    """A colour image of the same size with unequal channels: R = 40 + 10 x, G = 200 - 12 y,
    B = 60 + 5 (x + y); pixel (0, 0) is (40, 200, 60)."""
    y, x = np.mgrid[0:MB_HEIGHT, 0:MB_WIDTH]
    return np.dstack([40 + 10 * x, 200 - 12 * y, 60 + 5 * (x + y)]).astype(np.uint8)


def oiiotool(*args):
    subprocess.run(["oiiotool", *args], check=True)


def png_chunk(kind, data):
    return (struct.pack(">I", len(data)) + kind + data +
            struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))


def write_png(path, array, colour_type, bit_depth):
    """A minimal PNG (IHDR, one IDAT, IEND) as libpng or png++ writes it: rows with filter 0."""
    h, w = array.shape[:2]
    dtype = ">u2" if bit_depth == 16 else "u1"
    rows = b"".join(b"\x00" + array[y].astype(dtype).tobytes() for y in range(h))
    ihdr = struct.pack(">IIBBBBB", w, h, bit_depth, colour_type, 0, 0, 0)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", ihdr) +
                png_chunk(b"IDAT", zlib.compress(rows, 9)) + png_chunk(b"IEND", b""))


def write_pfm(path, array, big_endian):
    """Middlebury's PFM: 'Pf' (grey) or 'PF' (RGB), scale -1 (little-endian) or 1 (big)."""
    h, w = array.shape[:2]
    magic = "PF" if array.ndim == 3 else "Pf"
    scale = "1.0" if big_endian else "-1.0"
    rows = np.flipud(array).astype(">f4" if big_endian else "<f4")  # bottom row first
    with open(path, "wb") as f:
        f.write(f"{magic}\n{w} {h}\n{scale}\n".encode() + rows.tobytes())


def main():
    os.chdir(os.path.dirname(os.path.abspath(__file__)))  # writes beside this script
    # Synthetic ground truth in the layout of Middlebury 2006 (third size): 8-bit grey as
    # published, value = 3 x disparity, 0 = unknown; also as RGB with R = G = B (as a
    # re-published copy stores it) and as RGBA with opaque alpha.
    grey = mb_layout_stored()
    opaque = np.full_like(grey, 255)
    write_png("mb_layout_grey.png", grey, colour_type=0, bit_depth=8)
    write_png("mb_layout_rgb.png", np.dstack([grey] * 3), colour_type=2, bit_depth=8)
    write_png("mb_layout_rgba.png", np.dstack([grey] * 3 + [opaque]), colour_type=6, bit_depth=8)
    # The disparity itself as Middlebury's PFM, both byte orders: value / 3, unknown +inf.
    disparity = np.where(grey == 0, np.inf, grey.astype(np.float64) / 3).astype(np.float32)
    write_pfm("mb_layout_disparity_le.pfm", disparity, big_endian=False)
    write_pfm("mb_layout_disparity_be.pfm", disparity, big_endian=True)
    write_pfm("mb_layout_disparity_rgb.pfm", np.dstack([disparity] * 3), big_endian=False)
    # A mask in the SDK's convention (255 = evaluate, 0 = unknown) stored as RGB and as
    # grey + opaque alpha.
    mask = np.where(grey == 0, 0, 255).astype(np.uint8)
    write_png("mask_rgb.png", np.dstack([mask] * 3), colour_type=2, bit_depth=8)
    write_png("mask_grey_alpha.png", np.dstack([mask, opaque]), 4, 8)
    # Refused: a colour image with unequal channels, and a mask whose alpha is not opaque.
    write_png("refused_colour.png", mb_layout_colour(), colour_type=2, bit_depth=8)
    alpha = opaque.copy()
    alpha[3, 5] = 0
    write_png("refused_transparent_mask.png", np.dstack([mask, alpha]), 4, 8)

    # KITTI 2015 style 16-bit grey PNGs (devkit: value = disparity x 256, or depth in m x
    # 256; 0 = unknown), 8 x 4, analytic: disparity (x, y) = 10 + x + y / 4 px, depth
    # (x, y) = 2 + x / 2 + y / 8 m, unknown where x == y.
    y, x = np.mgrid[0:4, 0:8]
    kitti_disp = np.round((10 + x + y / 4) * 256).astype(np.uint16)
    kitti_disp[x == y] = 0
    write_png("kitti_disparity.png", kitti_disp, colour_type=0, bit_depth=16)
    kitti_depth = np.round((2 + x / 2 + y / 8) * 256).astype(np.uint16)
    kitti_depth[x == y] = 0
    write_png("kitti_depth.png", kitti_depth, colour_type=0, bit_depth=16)
    # Refused before anything is allocated: a PNG header claiming 16000 x 16000 RGBA.
    with open("refused_huge_header.png", "wb") as f:
        ihdr = struct.pack(">IIBBBBB", 16000, 16000, 8, 6, 0, 0, 0)
        f.write(b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", ihdr) +
                png_chunk(b"IDAT", zlib.compress(b"\x00" * 64)) + png_chunk(b"IEND", b""))

    # Analytic depth for the other formats: 4 x 3, Z(x, y) = 1 + x / 4 + y / 2 m.
    y, x = np.mgrid[0:3, 0:4]
    depth = (1 + x / 4 + y / 2).astype(np.float32)
    # .npy as NumPy writes it: Fortran order, big-endian float32 and float64, float16, int64
    # (millimetres), bool (a mask); refused: object and structured dtypes, a huge shape.
    np.save("depth_fortran.npy", np.asfortranarray(depth))
    np.save("depth_big_endian_f4.npy", depth.astype(">f4"))
    np.save("depth_big_endian_f8.npy", depth.astype(">f8"))
    np.save("depth_f2.npy", depth.astype("<f2"))
    np.save("depth_mm_i8.npy", np.round(depth * 1000).astype("<i8"))
    np.save("mask_bool.npy", (x + y) % 2 == 0)
    np.save("refused_object.npy", depth.astype(object), allow_pickle=True)
    np.save("refused_structured.npy",
            np.zeros((3, 4), dtype=[("depth", "<f4"), ("confidence", "<f4")]))
    with open("refused_huge_shape.npy", "wb") as f:
        header = "{'descr': '<f4', 'fortran_order': False, 'shape': (100000, 100000), }"
        header += " " * (117 - len(header)) + "\n"
        f.write(b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header.encode() +
                b"\x00" * 16)
    # A PFM header claiming 100000 x 100000 with 16 bytes of data.
    with open("refused_huge_header.pfm", "wb") as f:
        f.write(b"Pf\n100000 100000\n-1.0\n" + b"\x00" * 16)
    write_pfm("refused_colour.pfm", np.dstack([depth, depth, depth + 1]), big_endian=False)

    # EXRs as image tools write them (oiiotool, from a PFM of the same depth).
    write_pfm("depth.pfm", depth, big_endian=False)
    write_pfm("depth_rgb.pfm", np.dstack([depth] * 3), big_endian=False)
    write_pfm("depth_colour.pfm", np.dstack([depth, depth, depth + 1]), big_endian=False)
    for name in ["Z", "Y", "R", "Depth", "depth.Z"]:
        oiiotool("depth.pfm", "--chnames", name, "-d", "float", "-o",
                 f"exr_channel_{name.replace('.', '_')}.exr")
    oiiotool("depth.pfm", "--chnames", "Y", "-d", "half", "-o", "exr_channel_Y_half.exr")
    oiiotool("depth_rgb.pfm", "--chnames", "R,G,B", "-d", "float", "-o", "exr_grey_rgb.exr")
    # Blender-style multilayer names: a colour layer and ViewLayer.Depth.Z.
    oiiotool("depth_colour.pfm", "--chnames", "ViewLayer.Combined.R,ViewLayer.Combined.G,"
             "ViewLayer.Combined.B", "depth.pfm", "--chnames", "ViewLayer.Depth.Z",
             "--chappend", "-d", "float", "-o", "exr_blender_layers.exr")
    # Ambiguous: two depth channels (two views), neither named plain Z or depth.
    oiiotool("depth.pfm", "--chnames", "left.Depth.Z", "depth_colour.pfm", "--ch", "2",
             "--chnames", "right.Depth.Z", "--chappend", "-d", "float", "-o", "exr_ambiguous.exr")
    oiiotool("depth_colour.pfm", "--chnames", "R,G,B", "-d", "float", "-o",
             "refused_exr_colour.exr")
    # Refused before allocating: 5 channels with the data window patched to 16384 x 16384
    # (2^28 pixels, 5 x 2^28 samples).
    oiiotool("depth_colour.pfm", "--chnames", "R,G,B", "depth_colour.pfm", "--ch", "0,1",
             "--chnames", "Z,mask", "--chappend", "-d", "float", "-o", "refused_huge_window.exr")
    data = bytearray(open("refused_huge_window.exr", "rb").read())
    at = data.find(b"dataWindow\x00box2i\x00") + len(b"dataWindow\x00box2i\x00") + 4
    data[at:at + 16] = struct.pack("<iiii", 0, 0, 16383, 16383)
    # Room for the 1024 chunk offsets such a window has (ZIP: 16 rows a chunk), all 0, so
    # that OpenEXR opens the file and the size check is what refuses it.
    end = 8
    while data[end] != 0:  # attributes: name, type, size, value; an empty name ends them
        end = data.index(0, data.index(0, end) + 1) + 1
        end += 4 + struct.unpack("<i", data[end:end + 4])[0]
    data[end + 1:end + 1 + 8] = bytes(1024 * 8)
    open("refused_huge_window.exr", "wb").write(bytes(data))
    exr_layouts()
    for f in ["depth.pfm", "depth_rgb.pfm", "depth_colour.pfm"]:
        os.remove(f)



def exr_layouts():
    """The EXR layouts other tools write, from depth.pfm and depth_colour.pfm: every OpenEXR
    compression (scan lines), tiles (2 x 2, with and without MIP levels) and two parts (the
    second holding Z + 1). `make_samples.py exr_layouts` remakes only these (oiiotool stamps
    what it writes, so remaking the others would change their bytes)."""
    for c in ["none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab"]:
        # As half, in which these values are exact: the lossless methods keep them exactly,
        # the lossy ones (pxr24, b44, dwa) within their error.
        oiiotool("depth.pfm", "--chnames", "Z", "-d", "half", "--compression", c, "-o",
                 f"exr_layout_{c}.exr")
    oiiotool("depth.pfm", "--chnames", "Z", "-d", "float", "--tile", "2", "2", "-o",
             "exr_layout_tiled.exr")
    oiiotool("depth.pfm", "--chnames", "Z", "-d", "float", "--tile", "2", "2", "-otex",
             "exr_layout_tiled_mipmap.exr")
    oiiotool("depth.pfm", "--chnames", "Z", "depth_colour.pfm", "--ch", "2", "--chnames", "Z",
             "--siappend", "-d", "float", "-o", "exr_layout_two_parts.exr")


if __name__ == "__main__":
    if sys.argv[1:] == ["exr_layouts"]:
        os.chdir(os.path.dirname(os.path.abspath(__file__)))
        y, x = np.mgrid[0:3, 0:4]
        depth = (1 + x / 4 + y / 2).astype(np.float32)
        write_pfm("depth.pfm", depth, big_endian=False)
        write_pfm("depth_colour.pfm", np.dstack([depth, depth, depth + 1]), big_endian=False)
        exr_layouts()
        os.remove("depth.pfm")
        os.remove("depth_colour.pfm")
    else:
        main()
