#pragma once
// The CCSDS OEM KVN parser (versions 1.0 and 2.0), the reading side of reports/oem.h, whose
// file comment describes the message layout, the number format and the comment rules:
//   Oem back = ParseOemKvn(WriteOemKvn(oem));   // same values, bit for bit
#include <stdexcept>
#include <string>

#include "reports/oem.h"

namespace lincov::reports {

/// A malformed message. what() is one line "OEM line N: KEYWORD: expected X, found Y"; the parts
/// are kept so that a caller can name the file: "FILE:N: KEYWORD: expected X, found Y".
class OemSyntaxError : public std::runtime_error {
 public:
  OemSyntaxError(int line, std::string keyword, std::string detail);
  int line() const { return line_; }                       ///< 1-based
  const std::string& keyword() const { return keyword_; }  ///< e.g. "REF_FRAME", "number"
  const std::string& detail() const { return detail_; }    ///< "expected X, found Y"

 private:
  int line_;
  std::string keyword_;
  std::string detail_;
};

/// Parses OEM KVN text (versions 1.0 and 2.0): blank lines anywhere, COMMENT lines in the
/// header, in metadata, before the ephemeris lines and in the covariance section, "KEY =
/// VALUE" with any blanks around '=', CR LF line ends, ephemeris lines with 6 or 9 numbers,
/// several covariance matrices per section (one section per segment is standard; more are
/// accepted and appended), covariance values in any line layout as long as each matrix has 21.
/// Keyword order within a block, time order and a common TIME_SYSTEM are not enforced.
/// Values are kept as written (trimmed); epochs are checked for format only.
/// Parsed states carry their line (OemEpochState::line) and segments the line of each metadata
/// keyword (OemSegment::keyword_lines), for messages about the values.
/// Throws OemSyntaxError "OEM line N: KEYWORD: expected X, found Y" on malformed input, e.g.: first
/// line not CCSDS_OEM_VERS or an unsupported version; unknown or repeated keyword in the header,
/// metadata or covariance section; missing mandatory keyword; META_START without META_STOP;
/// an ephemeris line with a bad epoch or not 6 or 9 numbers; a malformed number; a COMMENT
/// between ephemeris lines; a covariance matrix without EPOCH or with != 21 values; a
/// missing COVARIANCE_STOP; a segment without ephemeris lines; no segment at all.
Oem ParseOemKvn(const std::string& text);

}  // namespace lincov::reports
