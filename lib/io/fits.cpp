#include "io/fits.hpp"

#include <fitsio.h>

#include <cmath>
#include <cstring>

#include "core/error.hpp"

namespace sublens::io {

using core::DataError;
using core::InputError;
using core::Location;

namespace {

fitsfile* as_fits(void* handle) { return static_cast<fitsfile*>(handle); }

std::string cfitsio_message(int status) {
  char text[FLEN_STATUS];
  fits_get_errstatus(status, text);
  // Drain CFITSIO's message stack so it does not leak into the next error.
  fits_clear_errmsg();
  return std::string(text) + " (CFITSIO status " + std::to_string(status) + ")";
}

void check(int status, const std::string& file, const std::string& hdu, const std::string& what) {
  if (status) throw DataError(Location{file, hdu}, what, cfitsio_message(status));
}

}  // namespace

const TableColumn* Table::find(const std::string& name) const {
  for (const auto& column : columns) {
    if (column.name == name) return &column;
  }
  return nullptr;
}

double pixel_offset(int index, int size, double pixel_scale) {
  return (index - 0.5 * (size - 1)) * pixel_scale;
}

FitsWriter::FitsWriter(const std::string& path, const Provenance& provenance,
                       const std::string& label)
    : path_(path), label_(label.empty() ? path : label) {
  int status = 0;
  fitsfile* file = nullptr;
  fits_create_file(&file, path.c_str(), &status);
  if (status) throw InputError(Location{label_, {}}, "cannot create the FITS file", cfitsio_message(status));
  file_ = file;
  fits_create_img(file, DOUBLE_IMG, 0, nullptr, &status);
  check(status, label_, "PRIMARY", "cannot write the primary HDU");
  std::vector<FitsKeyword> keywords = {
      {"PROGRAM", provenance.tool, "sublens tool that wrote this file"},
      {"PROGVER", provenance.version, "sublens version"},
      {"GITHASH", provenance.git_commit, "git describe of the sublens build"},
      {"SEED", static_cast<long long>(provenance.seed), "random seed"},
      {"THREADS", static_cast<long long>(provenance.threads), "threads used"},
  };
  write_keywords(keywords, "PRIMARY");
  fits_write_key_longstr(file, "CMDLINE", provenance.command_line.c_str(), "command line", &status);
  for (std::size_t i = 0; i < provenance.inputs.size(); ++i) {
    const std::string n = std::to_string(i + 1);
    fits_write_key_longstr(file, ("INPUT" + n).c_str(), provenance.inputs[i].path.c_str(),
                           "input file", &status);
    fits_write_key_str(file, ("INSUM" + n).c_str(), provenance.inputs[i].sha256.c_str(),
                       "sha256 of the input", &status);
  }
  check(status, label_, "PRIMARY", "cannot write provenance keywords");
}

FitsWriter::~FitsWriter() {
  if (file_) {
    int status = 0;
    fits_close_file(as_fits(file_), &status);
  }
}

void FitsWriter::close() {
  if (!file_) return;
  int status = 0;
  fits_close_file(as_fits(file_), &status);
  file_ = nullptr;
  check(status, label_, {}, "cannot finish the FITS file");
}

void FitsWriter::write_keywords(const std::vector<FitsKeyword>& keywords, const std::string& hdu) {
  fitsfile* file = as_fits(file_);
  int status = 0;
  for (const auto& keyword : keywords) {
    // Names over 8 characters become HIERARCH keywords, which CFITSIO does by itself.
    const char* name = keyword.name.c_str();
    const char* comment = keyword.comment.c_str();
    if (const double* d = std::get_if<double>(&keyword.value)) {
      double value = *d;
      fits_update_key(file, TDOUBLE, name, &value, comment, &status);
    } else if (const long long* i = std::get_if<long long>(&keyword.value)) {
      LONGLONG value = *i;
      fits_update_key(file, TLONGLONG, name, &value, comment, &status);
    } else if (const bool* b = std::get_if<bool>(&keyword.value)) {
      int value = *b ? 1 : 0;
      fits_update_key(file, TLOGICAL, name, &value, comment, &status);
    } else {
      const std::string& text = std::get<std::string>(keyword.value);
      fits_update_key_longstr(file, name, text.c_str(), comment, &status);
    }
    check(status, label_, hdu, "cannot write keyword " + keyword.name);
  }
}

void FitsWriter::add_image(const std::string& extname, const Image& image, const std::string& bunit,
                           double pixel_scale_arcsec, const std::vector<FitsKeyword>& extra) {
  fitsfile* file = as_fits(file_);
  int status = 0;
  long axes[2] = {static_cast<long>(image.cols()), static_cast<long>(image.rows())};
  fits_create_img(file, DOUBLE_IMG, 2, axes, &status);
  check(status, label_, extname, "cannot create the image extension");
  std::vector<FitsKeyword> keywords = {{"EXTNAME", extname, "extension name"},
                                       {"BUNIT", bunit, "pixel unit"}};
  if (pixel_scale_arcsec > 0) {
    // A linear WCS in arcsec offsets from the image centre (pixel centres as documented).
    for (int axis = 1; axis <= 2; ++axis) {
      const std::string a = std::to_string(axis);
      const long size = axes[axis - 1];
      keywords.push_back({"CTYPE" + a, std::string(axis == 1 ? "OFFSETX" : "OFFSETY"), "offset"});
      keywords.push_back({"CUNIT" + a, std::string("arcsec"), "unit of the offset"});
      keywords.push_back({"CRPIX" + a, 0.5 * (size + 1), "reference pixel (image centre)"});
      keywords.push_back({"CRVAL" + a, 0.0, "offset at the reference pixel"});
      keywords.push_back({"CDELT" + a, pixel_scale_arcsec, "arcsec per pixel"});
    }
    keywords.push_back({"PIXSCALE", pixel_scale_arcsec, "arcsec per pixel"});
  }
  keywords.insert(keywords.end(), extra.begin(), extra.end());
  write_keywords(keywords, extname);
  const Image contiguous = image;  // RowMajor: x varies fastest, as FITS wants
  fits_write_img(file, TDOUBLE, 1, static_cast<LONGLONG>(contiguous.size()),
                 const_cast<double*>(contiguous.data()), &status);
  check(status, label_, extname, "cannot write the image data");
}

void FitsWriter::add_table(const std::string& extname, const Table& table,
                           const std::vector<FitsKeyword>& extra) {
  fitsfile* file = as_fits(file_);
  int status = 0;
  std::vector<std::string> names, forms, units;
  for (const auto& column : table.columns) {
    if (column.values.size() != table.rows()) {
      throw core::InternalError("FitsWriter::add_table: column " + column.name + " has " +
                                std::to_string(column.values.size()) + " rows, expected " +
                                std::to_string(table.rows()));
    }
    names.push_back(column.name);
    forms.push_back(column.integer ? "1K" : "1D");
    units.push_back(column.unit);
  }
  std::vector<char*> name_ptrs, form_ptrs, unit_ptrs;
  for (std::size_t i = 0; i < names.size(); ++i) {
    name_ptrs.push_back(names[i].data());
    form_ptrs.push_back(forms[i].data());
    unit_ptrs.push_back(units[i].data());
  }
  fits_create_tbl(file, BINARY_TBL, 0, static_cast<int>(names.size()), name_ptrs.data(),
                  form_ptrs.data(), unit_ptrs.data(), extname.c_str(), &status);
  check(status, label_, extname, "cannot create the table extension");
  write_keywords(extra, extname);
  for (std::size_t c = 0; c < table.columns.size(); ++c) {
    const auto& column = table.columns[c];
    if (column.values.empty()) continue;
    if (column.integer) {
      std::vector<LONGLONG> values(column.values.begin(), column.values.end());
      fits_write_col(file, TLONGLONG, static_cast<int>(c + 1), 1, 1,
                     static_cast<LONGLONG>(values.size()), values.data(), &status);
    } else {
      fits_write_col(file, TDOUBLE, static_cast<int>(c + 1), 1, 1,
                     static_cast<LONGLONG>(column.values.size()),
                     const_cast<double*>(column.values.data()), &status);
    }
    check(status, label_, extname, "cannot write column " + column.name);
  }
}

FitsReader::FitsReader(const std::string& path, const std::string& label)
    : path_(path), label_(label.empty() ? path : label) {
  int status = 0;
  fitsfile* file = nullptr;
  fits_open_file(&file, path.c_str(), READONLY, &status);
  if (status) {
    throw DataError(Location{label_, {}}, "cannot open as FITS", cfitsio_message(status),
                    "a readable FITS file");
  }
  file_ = file;
}

FitsReader::~FitsReader() {
  if (file_) {
    int status = 0;
    fits_close_file(as_fits(file_), &status);
  }
}

bool FitsReader::has_hdu(const std::string& extname) const {
  if (extname == "PRIMARY") return true;
  int status = 0;
  fits_movnam_hdu(as_fits(file_), ANY_HDU, const_cast<char*>(extname.c_str()), 0, &status);
  if (status) fits_clear_errmsg();
  return status == 0;
}

std::string FitsReader::describe_extensions() const {
  const std::vector<std::string> names = hdu_names();
  if (names.empty()) return "only the primary HDU";
  std::string text = "extensions ";
  for (std::size_t i = 0; i < names.size(); ++i)
    text += (i ? ", " : "") + (names[i].empty() ? std::string("(unnamed)") : names[i]);
  return text;
}

std::vector<std::string> FitsReader::hdu_names() const {
  std::vector<std::string> names;
  int count = 0, status = 0;
  fits_get_num_hdus(as_fits(file_), &count, &status);
  for (int i = 2; i <= count && !status; ++i) {
    int type = 0;
    fits_movabs_hdu(as_fits(file_), i, &type, &status);
    char value[FLEN_VALUE] = {0};
    int key_status = 0;
    fits_read_key(as_fits(file_), TSTRING, "EXTNAME", value, nullptr, &key_status);
    names.push_back(key_status ? std::string() : std::string(value));
  }
  if (status) fits_clear_errmsg();
  return names;
}

void FitsReader::move_to(const std::string& extname) const {
  int status = 0;
  if (extname == "PRIMARY") {
    int type = 0;
    fits_movabs_hdu(as_fits(file_), 1, &type, &status);
    check(status, label_, extname, "cannot read the primary HDU");
    return;
  }
  fits_movnam_hdu(as_fits(file_), ANY_HDU, const_cast<char*>(extname.c_str()), 0, &status);
  if (status) {
    fits_clear_errmsg();
    throw DataError(Location{label_, extname}, "no such HDU", describe_extensions());
  }
}

Image FitsReader::read_image(const std::string& extname) const {
  move_to(extname);
  fitsfile* file = as_fits(file_);
  int status = 0, type = 0, naxis = 0;
  fits_get_hdu_type(file, &type, &status);
  if (type != IMAGE_HDU) throw DataError(Location{label_, extname}, "not an image HDU");
  long axes[3] = {0, 0, 0};
  fits_get_img_dim(file, &naxis, &status);
  fits_get_img_size(file, 3, axes, &status);
  check(status, label_, extname, "cannot read the image size");
  if (naxis != 2 || axes[0] <= 0 || axes[1] <= 0) {
    throw DataError(Location{label_, extname}, "wrong image dimensions",
                    std::to_string(naxis) + " axes", "a 2-D image");
  }
  Image image(axes[1], axes[0]);
  int any_null = 0;
  double null_value = std::nan("");
  fits_read_img(file, TDOUBLE, 1, static_cast<LONGLONG>(image.size()), &null_value, image.data(),
                &any_null, &status);
  check(status, label_, extname, "cannot read the image data (truncated or corrupt file?)");
  return image;
}

Table FitsReader::read_table(const std::string& extname,
                             const std::vector<std::string>& required) const {
  move_to(extname);
  fitsfile* file = as_fits(file_);
  int status = 0, type = 0, ncols = 0;
  long nrows = 0;
  fits_get_hdu_type(file, &type, &status);
  if (type != BINARY_TBL) throw DataError(Location{label_, extname}, "not a binary table");
  fits_get_num_rows(file, &nrows, &status);
  fits_get_num_cols(file, &ncols, &status);
  check(status, label_, extname, "cannot read the table size");
  Table table;
  std::vector<int> wanted;
  std::vector<std::string> names;
  for (int c = 1; c <= ncols; ++c) {
    char key[FLEN_KEYWORD], value[FLEN_VALUE] = {0};
    std::snprintf(key, sizeof key, "TTYPE%d", c);
    int key_status = 0;
    fits_read_key(file, TSTRING, key, value, nullptr, &key_status);
    names.emplace_back(key_status ? "" : value);
  }
  auto index_of = [&](const std::string& name) {
    for (int c = 0; c < ncols; ++c) {
      if (strcasecmp(names[c].c_str(), name.c_str()) == 0) return c + 1;
    }
    return 0;
  };
  if (required.empty()) {
    for (int c = 1; c <= ncols; ++c) wanted.push_back(c);
  } else {
    for (const auto& name : required) {
      const int c = index_of(name);
      if (!c) {
        std::string have;
        for (const auto& n : names) have += (have.empty() ? "" : ", ") + n;
        throw DataError(Location{label_, extname}, "missing column " + name, "columns " + have);
      }
      wanted.push_back(c);
    }
  }
  for (std::size_t w = 0; w < wanted.size(); ++w) {
    const int c = wanted[w];
    TableColumn column;
    column.name = required.empty() ? names[c - 1] : required[w];
    int typecode = 0;
    long repeat = 0, width = 0;
    fits_get_coltype(file, c, &typecode, &repeat, &width, &status);
    column.integer = typecode == TLONGLONG || typecode == TLONG || typecode == TINT ||
                     typecode == TSHORT || typecode == TBYTE;
    column.values.resize(static_cast<std::size_t>(nrows));
    int any_null = 0;
    double null_value = std::nan("");
    if (nrows > 0) {
      fits_read_col(file, TDOUBLE, c, 1, 1, nrows, &null_value, column.values.data(), &any_null,
                    &status);
    }
    check(status, label_, extname, "cannot read column " + column.name);
    table.columns.push_back(std::move(column));
  }
  return table;
}

std::optional<double> FitsReader::keyword_double(const std::string& extname,
                                                 const std::string& key) const {
  move_to(extname);
  int status = 0;
  double value = 0;
  fits_read_key(as_fits(file_), TDOUBLE, key.c_str(), &value, nullptr, &status);
  if (status) {
    fits_clear_errmsg();
    return std::nullopt;
  }
  return value;
}

std::optional<std::string> FitsReader::keyword_string(const std::string& extname,
                                                      const std::string& key) const {
  move_to(extname);
  int status = 0;
  char* value = nullptr;
  fits_read_key_longstr(as_fits(file_), key.c_str(), &value, nullptr, &status);
  if (status) {
    fits_clear_errmsg();
    return std::nullopt;
  }
  std::string text(value);
  fits_free_memory(value, &status);
  return text;
}

double FitsReader::require_keyword_double(const std::string& extname, const std::string& key) const {
  auto value = keyword_double(extname, key);
  if (!value) throw DataError(Location{label_, extname}, "missing keyword " + key);
  if (!std::isfinite(*value)) {
    throw DataError(Location{label_, extname}, "non-finite keyword " + key,
                    core::to_string_exact(*value));
  }
  return *value;
}

}  // namespace sublens::io
