#include "vimu/host/dataset/png_file.hpp"

#include <png.h>
#include <zlib.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace vimu::host::dataset {
namespace {

struct PngError {
  char message[256] = {};
};

void on_error(png_structp png, png_const_charp message) {
  auto* error = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(error->message, sizeof error->message, "%s", message);
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}

// libpng reports errors by longjmp: this function holds no C++ object with a destructor
// between setjmp and the calls that may jump.
bool encode(std::FILE* file, const std::uint8_t* pixels, std::uint32_t width, std::uint32_t height, int level, png_bytep* rows,
            PngError& error) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, on_error, on_warning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, file);
  png_set_compression_level(png, level);
  // Rendered texture after the Sub filter has almost no repeated strings for LZ77 to find: run
  // lengths and Huffman codes alone (Z_RLE) compress it as well (the flat runs of a plain wall
  // too) at about half the time.
  png_set_compression_strategy(png, Z_RLE);
  png_set_filter(png, 0, PNG_FILTER_SUB);
  png_set_IHDR(png, info, width, height, 8, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  for (std::uint32_t r = 0; r < height; ++r) rows[r] = const_cast<png_bytep>(pixels + static_cast<std::size_t>(r) * width);
  png_set_rows(png, info, rows);
  png_write_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

void write_gray_png(const std::string& path, std::span<const std::uint8_t> pixels, std::uint32_t width, std::uint32_t height,
                    int compression_level) {
  if (pixels.size() < static_cast<std::size_t>(width) * height) throw std::logic_error("write_gray_png: too few pixels");
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) throw std::runtime_error("cannot create " + path + ": " + std::strerror(errno));
  std::vector<png_bytep> rows(height);
  PngError error;
  const bool encoded = encode(file, pixels.data(), width, height, compression_level, rows.data(), error);
  const bool flushed = std::fflush(file) == 0 && std::ferror(file) == 0;
  const int saved = errno;
  const bool closed = std::fclose(file) == 0;
  if (!encoded || !flushed || !closed) {
    throw std::runtime_error("cannot write " + path + ": " + (error.message[0] != 0 ? error.message : std::strerror(saved)) +
                             " (disk full?)");
  }
}

}  // namespace vimu::host::dataset
