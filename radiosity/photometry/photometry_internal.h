// radiosity/photometry/photometry_internal.h — what the photometry readers share
// (photometry.cpp, ies_reader.cpp, eulumdat_reader.cpp); not a public interface.
#pragma once

#include <string>
#include <vector>

#include "photometry/photometry.h"

namespace beamrad::photometry_internal {

/// "%.6g".
std::string Format(double x);

/// Expands the horizontal planes of a freshly read table to the full range the
/// symmetry implies (photometry.h) and sets Photometry::symmetry; `where`
/// ("file:line") names the line of the horizontal angles in the error thrown
/// for a range that matches no symmetry.
void ExpandSymmetry(Photometry* p, const std::string& where);

/// Throws InputError "file: …" when ∮ I dΩ of an otherwise valid table is not finite
/// (candela near the largest double).
void CheckFlux(const Photometry& p);

/// The lines of a text file, split at \n, \r\n or a lone \r. Throws InputError
/// for an unreadable file and for control bytes (a binary file), naming the line.
std::vector<std::string> ReadTextLines(const std::string& path, const std::string& what);

/// Numbers separated by blanks, tabs or commas, across lines, with the line
/// each came from (IES LM-63 after TILT=, and TILT files).
class NumberStream {
 public:
  NumberStream(const std::string& file, const std::vector<std::string>& lines, size_t first_line);
  /// The next number; throws InputError "file:line: <what>: …" when the file
  /// ends (naming the last line read: a truncated file) or the word is not a
  /// finite number.
  double Next(const std::string& what);
  /// An integer (the number must be integral), same errors.
  long NextInt(const std::string& what);
  /// Whether any number is left (skips blanks; a trailing ^Z counts as blank).
  bool AtEnd();
  /// Line (1-based) of the last number read, or of the position now.
  int Line() const { return line_ + 1; }
  std::string Where() const { return file_ + ":" + std::to_string(Line()); }

 private:
  bool NextWord(std::string* word);
  const std::string& file_;
  const std::vector<std::string>& lines_;
  size_t line_ = 0, pos_ = 0;
};

}  // namespace beamrad::photometry_internal
