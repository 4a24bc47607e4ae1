// FITS images and binary tables through CFITSIO, with named extensions, BUNIT, a linear
// WCS in arcsec offsets (astropy and ds9 show the right coordinates) and provenance in the
// primary HDU. Errors name the file and the HDU.
//
// Image convention: Image(iy, ix), row 0 is the bottom row (FITS pixel y = 1), x grows to
// the right. Pixel (ix, iy) has its centre at offset
//   x = (ix - (nx - 1) / 2) * pixel_scale,  y = (iy - (ny - 1) / 2) * pixel_scale  [arcsec].
#pragma once

#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "io/provenance.hpp"

namespace sublens::io {

using Image = Eigen::Array<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

using KeywordValue = std::variant<double, long long, std::string, bool>;
struct FitsKeyword {
  std::string name;  // up to 8 characters, or written as HIERARCH
  KeywordValue value;
  std::string comment;
};

struct TableColumn {
  std::string name;
  std::string unit;
  std::vector<double> values;
  bool integer = false;  // stored as 64-bit integers (e.g. particle TYPE)
};

struct Table {
  std::vector<TableColumn> columns;
  std::size_t rows() const { return columns.empty() ? 0 : columns.front().values.size(); }
  const TableColumn* find(const std::string& name) const;
};

// Writes one FITS file: the primary HDU holds only provenance; data go in named extensions.
// Use with AtomicOutput: pass its temp_path().
class FitsWriter {
 public:
  FitsWriter(const std::string& path, const Provenance& provenance, const std::string& label = {});
  FitsWriter(const FitsWriter&) = delete;
  FitsWriter& operator=(const FitsWriter&) = delete;
  ~FitsWriter();

  // pixel_scale > 0 adds the arcsec WCS; extra keywords follow.
  void add_image(const std::string& extname, const Image& image, const std::string& bunit,
                 double pixel_scale_arcsec, const std::vector<FitsKeyword>& extra = {});
  void add_table(const std::string& extname, const Table& table,
                 const std::vector<FitsKeyword>& extra = {});
  void close();

 private:
  void write_keywords(const std::vector<FitsKeyword>& keywords, const std::string& hdu);
  void* file_ = nullptr;  // fitsfile*
  std::string path_;
  std::string label_;
};

class FitsReader {
 public:
  explicit FitsReader(const std::string& path, const std::string& label = {});
  FitsReader(const FitsReader&) = delete;
  FitsReader& operator=(const FitsReader&) = delete;
  ~FitsReader();

  bool has_hdu(const std::string& extname) const;
  std::vector<std::string> hdu_names() const;
  // What an error message says the file holds: "only the primary HDU" or "extensions A,
  // (unnamed), B" (an extension without EXTNAME is "(unnamed)").
  std::string describe_extensions() const;
  Image read_image(const std::string& extname) const;
  // Reads the named columns (all columns when empty); DataError when one is missing.
  Table read_table(const std::string& extname, const std::vector<std::string>& required = {}) const;

  std::optional<double> keyword_double(const std::string& extname, const std::string& key) const;
  std::optional<std::string> keyword_string(const std::string& extname,
                                            const std::string& key) const;
  double require_keyword_double(const std::string& extname, const std::string& key) const;
  const std::string& label() const { return label_; }

 private:
  void move_to(const std::string& extname) const;
  void* file_ = nullptr;  // fitsfile*
  std::string path_;
  std::string label_;  // the name the user gave (for messages)
};

// Pixel-centre offsets of an image axis in arcsec (see the convention above).
double pixel_offset(int index, int size, double pixel_scale);

}  // namespace sublens::io
