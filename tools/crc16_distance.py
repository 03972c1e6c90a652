#!/usr/bin/python3
"""Which 16-bit CRC polynomials reach Hamming distance 5 (and 6) over a codeword of BITS bits,
the classic sample check's being 192 (TIME id 16, covered data 160, check 16). A CRC is linear:
an error pattern passes exactly when the XOR of its bits' syndromes (x^i mod g) is zero, so
distance >= 5 holds when the single-bit syndromes are non-zero and distinct, their pairwise
XORs are distinct and non-zero (weights 2 and 4) and none equals a single one (weight 3); a
polynomial with the factor x + 1 also catches every odd weight, so for it 5 means 6.

Usage: tools/crc16_distance.py [BITS=192]   (python3-numpy; about 40 s on one core)"""
import sys

import numpy as np


def syndromes(poly, bits):
    out, r = np.zeros(bits, dtype=np.int64), 1
    for i in range(bits):
        out[i] = r
        r <<= 1
        if r & 0x10000:
            r ^= 0x10000 | poly
    return out


def main():
    bits = int(sys.argv[1]) if len(sys.argv) > 1 else 192
    upper = np.triu_indices(bits, 1)
    five, six = [], []
    for poly in range(1, 0x10000, 2):
        s = syndromes(poly, bits)
        if (s == 0).any() or len(np.unique(s)) < bits:
            continue
        pairs = s[upper[0]] ^ s[upper[1]]
        if (pairs == 0).any() or len(np.unique(pairs)) < len(pairs) or np.isin(s, pairs).any():
            continue
        five.append(poly)
        if bin(poly).count("1") % 2 == 1:  # g(x) = x^16 + poly has an even number of terms: x + 1 divides it
            six.append(poly)
    print(f"{bits}-bit codewords: {len(five)} polynomials with Hamming distance >= 5, {len(six)} with >= 6")
    print("distance >= 5:", " ".join(f"0x{p:04X}" for p in five))
    for name, poly in (("CRC-16/CCITT (0x1021)", 0x1021), ("CRC-16/M17 (0x5935)", 0x5935)):
        print(f"{name}: {'distance >= 5' if poly in five else 'distance <= 4'}")


if __name__ == "__main__":
    main()
