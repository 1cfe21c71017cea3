# SPDX-License-Identifier: Apache-2.0
# reshape_npy.py IN OUT ROWS COLS (perf/compare/outputs.sh): float64 1-D .npy -> float32 ROWS x COLS .npy (first ROWS*COLS values)
import sys, ast, array
src, dst, rows, cols = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
b = open(src, 'rb').read()
hl = int.from_bytes(b[8:10], 'little'); hdr = ast.literal_eval(b[10:10+hl].decode())
assert hdr['descr'] == '<f8'
a = array.array('d'); a.frombytes(b[10+hl:10+hl+8*rows*cols])
f = array.array('f', a)
h = "{'descr': '<f4', 'fortran_order': False, 'shape': (%d, %d), }" % (rows, cols)
h += ' ' * ((64 - (10 + len(h) + 1) % 64) % 64) + '\n'
open(dst, 'wb').write(b'\x93NUMPY\x01\x00' + len(h).to_bytes(2, 'little') + h.encode() + f.tobytes())
