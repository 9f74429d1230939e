// NpyArray: one array in numpy's .npy format (versions 1.0, 2.0 and 3.0), parsed from and
// serialised to bytes, and its conversion to the float32 columns the datasets hold. The format
// (numpy's format.py): the magic "\x93NUMPY", major and minor version bytes, the header length
// (little-endian uint16 for 1.0, uint32 for 2.0 / 3.0), then an ASCII (3.0: UTF-8) Python dict
// literal {'descr': ..., 'fortran_order': ..., 'shape': (...), } padded with spaces and a final
// '\n' so that the data starts on a 64-byte boundary, then the raw C-order data.
//
// Only what datasets hold is accepted: little-endian (or byte-order-free) bool, signed / unsigned
// integers and floats of 2, 4 and 8 bytes. Big-endian, Fortran-order, object (pickled), string and
// structured arrays are refused with a message that says how to re-save the array; so is data
// shorter or longer than the shape implies. Nothing here reads files: npz.h does.
//
// Call order: ParseNpy(bytes) -> ToFloat32(array); or build an NpyArray (MakeNpyF32 ...) ->
// SerializeNpy. Plain functions on value types; thread-safe on distinct arrays.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"

namespace dfc::replay {

struct NpyArray {
  std::string dtype;                // numpy descr as stored: "<f4", "<f8", "|b1", "<i8", "|u1", ...
  std::vector<std::int64_t> shape;  // empty for a 0-d (scalar) array
  std::vector<char> data;           // C order, little-endian, NumElements() * ItemSize() bytes

  // Product of the shape (1 for a scalar).
  std::int64_t NumElements() const;
  // Bytes per element of `dtype`; 0 when the dtype is not one ParseNpy accepts.
  int ItemSize() const;
};

// Bytes per element of a supported numpy descr ("<f4" -> 4, "|b1" -> 1); 0 for anything else.
int NpyItemSize(const std::string& dtype);

// Parses a whole .npy file held in memory. `context` (a file name, "file.npz: key 'rewards'")
// starts every error message.
StatusOr<NpyArray> ParseNpy(const char* bytes, std::size_t size, const std::string& context);
inline StatusOr<NpyArray> ParseNpy(const std::vector<char>& bytes, const std::string& context) {
  return ParseNpy(bytes.data(), bytes.size(), context);
}

// The .npy bytes numpy itself would write for `array` (version 1.0, or 2.0 when the header does
// not fit 1.0's 16-bit length), data 64-byte aligned. `array` must be well formed (a supported
// dtype and data of exactly the size the shape implies); that is checked.
std::vector<char> SerializeNpy(const NpyArray& array);

// Every element converted to float32: floats are rounded, integers converted, bool -> 0 / 1.
// Fails (naming `context`) only for a dtype ParseNpy would not have accepted.
StatusOr<std::vector<float>> ToFloat32(const NpyArray& array, const std::string& context);

// Builders for writers and tests. `values` must hold exactly the product of `shape` elements.
NpyArray MakeNpyF32(const std::vector<float>& values, std::vector<std::int64_t> shape);
NpyArray MakeNpyF64(const std::vector<double>& values, std::vector<std::int64_t> shape);
NpyArray MakeNpyBool(const std::vector<bool>& values, std::vector<std::int64_t> shape);
NpyArray MakeNpyI64(const std::vector<std::int64_t>& values, std::vector<std::int64_t> shape);

}  // namespace dfc::replay
