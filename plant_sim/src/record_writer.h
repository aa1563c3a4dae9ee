// The writers of roller_plant's record: CSV text (the fast %.17g formatter of csv_format.h) and NumPy .npy.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "plant_record.h"

namespace plant {

/// Buffered CSV writer; numbers as printf("%.17g") (exact: every double round-trips) by the fast
/// integer formatter of csv_format.h: deterministic and ~3x cheaper than std::to_chars.
class CsvWriter {
 public:
  /// Writes to `f` (not owned) through a 1 MiB buffer.
  explicit CsvWriter(std::FILE *f) : f_(f), buf_(new char[kCap]) {}
  /// Room for one CSV row of numbers: a pointer to at least kRowRoom writable bytes; pass the end of
  /// what was written to commit_row() (one capacity check per row instead of one per field).
  static constexpr size_t kRowRoom = kRecordColumns * 48;
  char *row_begin() {
    if (n_ + kRowRoom > kCap) flush();
    return buf_.get() + n_;
  }
  /// Commits the row written from row_begin() up to `end`.
  void commit_row(char *end) { n_ = static_cast<size_t>(end - buf_.get()); }
  /// Appends the text s (the header).
  void str(const char *s) {
    const size_t len = std::strlen(s);
    if (n_ + len + 512 > kCap) flush();
    if (len > kCap - 512) {  // longer than the buffer (not in practice): write through
      ok_ &= std::fwrite(s, 1, len, f_) == len;
      return;
    }
    std::memcpy(buf_.get() + n_, s, len);
    n_ += len;
  }
  /// After a commit_row(): flush when the buffer is nearly full (as eol()).
  void end_row() {
    if (n_ > kCap - 512) flush();
  }
  /// Appends the line end.
  void eol() {
    if (n_ + 1 > kCap) flush();
    buf_[n_++] = '\n';
    if (n_ > kCap - 512) flush();
  }
  /// Writes the buffer out; false when this or an earlier write failed.
  bool flush() {
    const bool ok = ok_ && std::fwrite(buf_.get(), 1, n_, f_) == n_;
    n_ = 0;
    ok_ = ok;  // a failed intermediate flush makes the final one report the error
    return ok;
  }

 private:
  static constexpr size_t kCap = 1 << 20;
  std::FILE *f_;
  std::unique_ptr<char[]> buf_;  ///< one allocation per run
  size_t n_ = 0;
  bool ok_ = true;
};

/// NumPy .npy (format version 1.0) writer for a 1-D structured array of little-endian float64 fields:
/// the header (magic, version, length, the dict with 'descr', 'fortran_order', 'shape') is written with room
/// for the largest row count and patched with the actual count at close(); rows are the doubles' bytes
/// as they are in memory (the host must be little-endian). Needs a seekable regular file.
class NpyWriter {
 public:
  /// Writes to `f` (not owned, seekable) the record of the float64 fields named `fields`.
  NpyWriter(std::FILE *f, std::vector<std::string> fields)
      : f_(f), fields_(std::move(fields)), n_cols_(fields_.size()), buf_(kCap) {
    const std::string h = header(0);
    ok_ = std::fwrite(h.data(), 1, h.size(), f_) == h.size();
  }
  /// Room for one row: a pointer to fields().size() doubles; then commit_row().
  double *row_begin() {
    if (n_ + n_cols_ > kCap) flush();
    return buf_.data() + n_;
  }
  /// Commits the row written at row_begin().
  void commit_row() {
    n_ += n_cols_;
    ++rows_;
  }
  /// One row of the record (the writer made with kRecordColumnNames): t_s, then the Outputs' doubles as one
  /// copy of the struct, which plant_record.h declares in the record's column order (both generated from
  /// plant_sim/plant_record.toml; the same values as record_row(), one block move instead of a store per field).
  void put_record_row(double t_s, const Outputs &o) {
    static_assert(std::is_standard_layout_v<Outputs> && sizeof(Outputs) == (kRecordColumns - 1) * sizeof(double),
                  "Outputs is the record's columns after t_s, all double, without padding");
    double *r = row_begin();
    r[0] = t_s;
    std::memcpy(r + 1, &o, sizeof o);
    commit_row();
  }
  /// Writes the buffered rows out; false when this or an earlier write failed.
  bool flush() {
    const bool ok = ok_ && std::fwrite(buf_.data(), sizeof(double), n_, f_) == n_;
    n_ = 0;
    ok_ = ok;
    return ok;
  }
  /// Flushes the rows and writes the final header (the row count) over the provisional one.
  bool finish() {
    if (!flush()) return false;
    const std::string h = header(rows_);
    ok_ = std::fseek(f_, 0, SEEK_SET) == 0 && std::fwrite(h.data(), 1, h.size(), f_) == h.size() &&
          std::fseek(f_, 0, SEEK_END) == 0;
    return ok_;
  }

 private:
  /// The complete header for `rows` rows; its length does not depend on `rows` (padded for 20 digits), a
  /// multiple of 64 bytes as numpy writes it.
  std::string header(uint64_t rows) const {
    std::string d = "{'descr': [";
    for (size_t i = 0; i < fields_.size(); ++i) d += (i ? ", ('" : "('") + fields_[i] + "', '<f8')";
    d += "], 'fortran_order': False, 'shape': (";
    const std::string n = std::to_string(rows);
    d += n + ",), }" + std::string(20 - n.size(), ' ');
    const size_t total = (10 + d.size() + 1 + 63) / 64 * 64;
    d.append(total - 10 - d.size() - 1, ' ');
    d += '\n';
    const size_t len = d.size();
    std::string h("\x93NUMPY\x01\x00", 8);
    h += static_cast<char>(len & 0xFF);
    h += static_cast<char>(len >> 8);
    return h + d;
  }
  static constexpr size_t kCap = 1 << 17;  ///< doubles (1 MiB)
  std::FILE *f_;
  std::vector<std::string> fields_;
  size_t n_cols_;  ///< fields_.size() (per row: no vector arithmetic)
  std::vector<double> buf_;
  size_t n_ = 0;
  uint64_t rows_ = 0;
  bool ok_ = true;
};
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the .npy writer stores the host's doubles as '<f8'");

}  // namespace plant
