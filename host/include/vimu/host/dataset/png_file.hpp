#pragma once
// 8-bit grayscale PNG files by libpng; every failure (a full disk, a bad path) is an exception
// naming the file.
#include <cstdint>
#include <span>
#include <string>

namespace vimu::host::dataset {

// compression_level: zlib's 0..9 (1: fast, what a dataset of thousands of frames wants), with
// the Sub filter and zlib's run-length strategy.
void write_gray_png(const std::string& path, std::span<const std::uint8_t> pixels, std::uint32_t width, std::uint32_t height,
                    int compression_level = 1);

}  // namespace vimu::host::dataset
