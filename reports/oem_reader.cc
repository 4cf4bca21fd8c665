#include "reports/oem_reader.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <optional>
#include <set>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "reports/oem_syntax.h"

namespace lincov::reports {
namespace {

using oem_syntax::kComment;
using oem_syntax::kLowerTriangleSize;
using oem_syntax::kVersionKeyword;
constexpr std::size_t kStateNumbers = 6;                  // X Y Z X_DOT Y_DOT Z_DOT
constexpr std::size_t kStateWithAccelerationNumbers = 9;  // ... X_DDOT Y_DDOT Z_DDOT

// ---------------------------------------------------------------------------------------
// Numbers

// Parses a whole token as a finite double; accepts an optional leading '+' (502.0 7.5.6).
bool ParseDouble(std::string_view token, double* value) {
  if (!token.empty() && token.front() == '+') {
    token.remove_prefix(1);
    if (!token.empty() && token.front() == '-') return false;
  }
  if (token.empty()) return false;
  const char* end = token.data() + token.size();
  const auto result = std::from_chars(token.data(), end, *value, std::chars_format::general);
  return result.ec == std::errc() && result.ptr == end && std::isfinite(*value);
}

bool ParseInt(std::string_view token, int* value) {
  if (!token.empty() && token.front() == '+') {
    token.remove_prefix(1);
    if (!token.empty() && token.front() == '-') return false;
  }
  if (token.empty()) return false;
  const char* end = token.data() + token.size();
  const auto result = std::from_chars(token.data(), end, *value);
  return result.ec == std::errc() && result.ptr == end;
}

// ---------------------------------------------------------------------------------------
// Text

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

std::string_view Trim(std::string_view text) {
  while (!text.empty() && IsBlank(text.front())) text.remove_prefix(1);
  while (!text.empty() && IsBlank(text.back())) text.remove_suffix(1);
  return text;
}

std::vector<std::string_view> SplitBlanks(std::string_view text) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && IsBlank(text[i])) ++i;
    const std::size_t start = i;
    while (i < text.size() && !IsBlank(text[i])) ++i;
    if (i > start) tokens.push_back(text.substr(start, i - start));
  }
  return tokens;
}

// ---------------------------------------------------------------------------------------
// Parser

struct SourceLine {
  int number;             // 1-based
  std::string_view text;  // trimmed of blanks and of the line terminator
};

// Splits at LF, CR LF or a lone CR (502.0 7.3.7).
std::vector<SourceLine> SplitLines(const std::string& text) {
  std::vector<SourceLine> lines;
  const std::string_view all(text);
  std::size_t start = 0;
  int number = 1;
  for (std::size_t i = 0; i <= all.size(); ++i) {
    if (i == all.size() || all[i] == '\n' || all[i] == '\r') {
      lines.push_back({number++, Trim(all.substr(start, i - start))});
      if (i < all.size() && all[i] == '\r' && i + 1 < all.size() && all[i + 1] == '\n') ++i;
      start = i + 1;
    }
  }
  return lines;
}

[[noreturn]] void Fail(int line, const std::string& message) {
  throw std::runtime_error(fmt::format("OEM line {}: {}", line, message));
}

bool IsComment(std::string_view text) {
  return text.substr(0, kComment.size()) == kComment &&
         (text.size() == kComment.size() || IsBlank(text[kComment.size()]));
}

std::string CommentText(std::string_view text) {
  return std::string(Trim(text.substr(kComment.size())));
}

bool IsKeywordChar(char c) { return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_'; }

struct KeyValue {
  std::string key;
  std::string value;
};

// "KEY = VALUE" -> {KEY, VALUE}; nullopt if the line has no '='.
std::optional<KeyValue> SplitKeyValue(const SourceLine& line) {
  const std::size_t eq = line.text.find('=');
  if (eq == std::string_view::npos) return std::nullopt;
  const std::string_view key = Trim(line.text.substr(0, eq));
  const std::string_view value = Trim(line.text.substr(eq + 1));
  if (key.empty()) Fail(line.number, fmt::format("no keyword before '=' in '{}'", line.text));
  for (char c : key) {
    if (!IsKeywordChar(c)) {
      Fail(line.number,
           fmt::format("malformed keyword '{}' (502.0 7.4.4: upper case, no blanks)", key));
    }
  }
  if (value.empty()) Fail(line.number, fmt::format("empty value for {}", key));
  return KeyValue{std::string(key), std::string(value)};
}

void RequireEpoch(const SourceLine& line, std::string_view what, const std::string& value) {
  if (!IsOemEpoch(value)) {
    Fail(line.number, fmt::format("{} '{}' is not a 502.0 epoch (YYYY-MM-DDThh:mm:ss[.d...] or "
                                  "YYYY-DDDThh:mm:ss[.d...])",
                                  what, value));
  }
}

class Parser {
 public:
  explicit Parser(const std::string& text) : lines_(SplitLines(text)) {}

  Oem Run() {
    std::size_t i = 0;
    while (i < lines_.size() && lines_[i].text.empty()) ++i;
    if (i == lines_.size()) Fail(lines_.back().number, "empty message (no CCSDS_OEM_VERS)");
    ParseVersion(lines_[i]);
    for (++i; i < lines_.size(); ++i) {
      const SourceLine& line = lines_[i];
      if (line.text.empty()) continue;
      switch (state_) {
        case State::kHeader:
          HeaderLine(line);
          break;
        case State::kMetadata:
          MetadataLine(line);
          break;
        case State::kData:
          DataLine(line);
          break;
        case State::kCovariance:
          CovarianceLine(line);
          break;
        case State::kAfterCovariance:
          AfterCovarianceLine(line);
          break;
      }
    }
    int last = 1;  // the last non-blank line, where an unfinished block is reported
    for (const SourceLine& line : lines_) {
      if (!line.text.empty()) last = line.number;
    }
    switch (state_) {
      case State::kHeader:
        Fail(last, "end of message before the first META_START (no segment)");
      case State::kMetadata:
        Fail(last, fmt::format("end of message: missing META_STOP (META_START at line {})",
                               block_start_line_));
      case State::kCovariance:
        Fail(last, fmt::format("end of message: missing COVARIANCE_STOP (COVARIANCE_START at "
                               "line {})",
                               block_start_line_));
      case State::kData:
      case State::kAfterCovariance:
        FinishSegment(last);
        break;
    }
    return std::move(oem_);
  }

 private:
  enum class State { kHeader, kMetadata, kData, kCovariance, kAfterCovariance };

  void ParseVersion(const SourceLine& line) {
    const auto kv = SplitKeyValue(line);
    if (!kv || kv->key != kVersionKeyword) {
      Fail(line.number,
           fmt::format("the first line must be '{} = 2.0', got '{}'", kVersionKeyword, line.text));
    }
    if (kv->value != "1.0" && kv->value != "2.0") {
      Fail(line.number, fmt::format("unsupported {} '{}' (this reader knows 1.0 and 2.0)",
                                    kVersionKeyword, kv->value));
    }
  }

  void CheckNotSeen(const SourceLine& line, const std::string& key) {
    if (!seen_.insert(key).second) Fail(line.number, fmt::format("repeated keyword {}", key));
  }

  void HeaderLine(const SourceLine& line) {
    if (IsComment(line.text)) {
      oem_.comments.push_back(CommentText(line.text));
      return;
    }
    if (line.text == "META_START") {
      if (!seen_.count("CREATION_DATE")) Fail(line.number, "header has no CREATION_DATE");
      if (!seen_.count("ORIGINATOR")) Fail(line.number, "header has no ORIGINATOR");
      StartSegment(line);
      return;
    }
    const auto kv = SplitKeyValue(line);
    if (!kv)
      Fail(line.number,
           fmt::format("expected a header keyword or META_START, got '{}'", line.text));
    CheckNotSeen(line, kv->key);
    if (kv->key == "CREATION_DATE") {
      RequireEpoch(line, kv->key, kv->value);
      oem_.creation_date = kv->value;
    } else if (kv->key == "ORIGINATOR") {
      oem_.originator = kv->value;
    } else {
      Fail(line.number, fmt::format("unknown header keyword {}", kv->key));
    }
  }

  void StartSegment(const SourceLine& line) {
    oem_.segments.emplace_back();
    seen_.clear();
    block_start_line_ = line.number;
    segment_start_line_ = line.number;
    state_ = State::kMetadata;
  }

  void FinishSegment(int line_number) {
    if (segment().states.empty()) {
      Fail(line_number, fmt::format("segment starting at line {} has no ephemeris data lines",
                                    segment_start_line_));
    }
  }

  OemSegment& segment() { return oem_.segments.back(); }

  std::string* MetadataText(const std::string& key) {
    OemSegment& s = segment();
    if (key == "OBJECT_NAME") return &s.object_name;
    if (key == "OBJECT_ID") return &s.object_id;
    if (key == "CENTER_NAME") return &s.center_name;
    if (key == "REF_FRAME") return &s.ref_frame;
    if (key == "TIME_SYSTEM") return &s.time_system;
    if (key == "INTERPOLATION") return &s.interpolation;
    return nullptr;
  }

  std::string* MetadataEpoch(const std::string& key) {
    OemSegment& s = segment();
    if (key == "START_TIME") return &s.start_time;
    if (key == "STOP_TIME") return &s.stop_time;
    if (key == "USEABLE_START_TIME") return &s.useable_start_time;
    if (key == "USEABLE_STOP_TIME") return &s.useable_stop_time;
    if (key == "REF_FRAME_EPOCH") return &s.ref_frame_epoch;
    return nullptr;
  }

  void MetadataLine(const SourceLine& line) {
    if (IsComment(line.text)) {
      segment().comments.push_back(CommentText(line.text));
      return;
    }
    if (line.text == "META_STOP") {
      for (const char* key : {"OBJECT_NAME", "OBJECT_ID", "CENTER_NAME", "REF_FRAME", "TIME_SYSTEM",
                              "START_TIME", "STOP_TIME"}) {
        if (!seen_.count(key)) {
          Fail(line.number, fmt::format("metadata block (META_START at line {}) has no {}",
                                        block_start_line_, key));
        }
      }
      state_ = State::kData;
      return;
    }
    const auto kv = SplitKeyValue(line);
    if (!kv) {
      Fail(line.number, fmt::format("missing META_STOP (META_START at line {}) before '{}'",
                                    block_start_line_, line.text));
    }
    CheckNotSeen(line, kv->key);
    if (std::string* text = MetadataText(kv->key)) {
      *text = kv->value;
    } else if (std::string* epoch = MetadataEpoch(kv->key)) {
      RequireEpoch(line, kv->key, kv->value);
      *epoch = kv->value;
    } else if (kv->key == "INTERPOLATION_DEGREE") {
      int degree = 0;
      if (!ParseInt(kv->value, &degree) || degree < 0) {
        Fail(line.number,
             fmt::format("INTERPOLATION_DEGREE '{}' is not a non-negative integer", kv->value));
      }
      segment().interpolation_degree = degree;
    } else {
      Fail(line.number, fmt::format("unknown metadata keyword {} (502.0 table 5-3)", kv->key));
    }
  }

  void DataLine(const SourceLine& line) {
    OemSegment& s = segment();
    if (IsComment(line.text)) {
      if (!s.states.empty()) {
        Fail(line.number,
             "COMMENT between ephemeris data lines (502.0 7.8.9 allows comments "
             "only before the first one)");
      }
      s.data_comments.push_back(CommentText(line.text));
      return;
    }
    if (line.text == "META_START") {
      FinishSegment(line.number);
      StartSegment(line);
      return;
    }
    if (line.text == "COVARIANCE_START") {
      StartCovariance(line);
      return;
    }
    if (line.text.find('=') != std::string_view::npos || line.text == "META_STOP" ||
        line.text == "COVARIANCE_STOP") {
      Fail(line.number, fmt::format("unexpected '{}' in the ephemeris data (META_START at line "
                                    "{})",
                                    line.text, segment_start_line_));
    }
    const std::vector<std::string_view> tokens = SplitBlanks(line.text);
    const std::string epoch(tokens.front());
    RequireEpoch(line, "ephemeris epoch", epoch);
    const std::size_t n = tokens.size() - 1;
    if (n != kStateNumbers && n != kStateWithAccelerationNumbers) {
      Fail(line.number, fmt::format("ephemeris data line has {} numbers after the epoch, expected "
                                    "{} (position, velocity) or {} (and acceleration)",
                                    n, kStateNumbers, kStateWithAccelerationNumbers));
    }
    std::array<double, kStateWithAccelerationNumbers> v{};
    for (std::size_t i = 0; i < n; ++i) v[i] = Number(line, tokens[i + 1]);
    OemEpochState state{epoch, v[0], v[1], v[2], v[3], v[4], v[5]};
    if (n == kStateWithAccelerationNumbers) state.acceleration = {v[6], v[7], v[8]};
    s.states.push_back(std::move(state));
  }

  static double Number(const SourceLine& line, std::string_view token) {
    double value = 0.0;
    if (!ParseDouble(token, &value)) {
      Fail(line.number, fmt::format("'{}' is not a finite number", token));
    }
    return value;
  }

  void StartCovariance(const SourceLine& line) {
    state_ = State::kCovariance;
    block_start_line_ = line.number;
    matrix_open_ = false;
    pending_comments_.clear();
  }

  // Closes the open matrix, if any, checking it has all 21 values.
  void CloseMatrix(const SourceLine& line) {
    if (!matrix_open_) return;
    if (matrix_count_ != kLowerTriangleSize) {
      Fail(line.number, fmt::format("covariance matrix (EPOCH at line {}) has {} values, "
                                    "expected {} (lower triangle of 6x6)",
                                    matrix_epoch_line_, matrix_count_, kLowerTriangleSize));
    }
    segment().covariances.push_back(std::move(matrix_));
    matrix_open_ = false;
  }

  void CovarianceLine(const SourceLine& line) {
    if (IsComment(line.text)) {
      if (matrix_open_ && matrix_count_ == 0) {
        Fail(line.number, fmt::format("COMMENT inside the covariance matrix with EPOCH at line {}",
                                      matrix_epoch_line_));
      }
      CloseMatrix(line);
      pending_comments_.push_back(CommentText(line.text));
      return;
    }
    if (line.text == "COVARIANCE_STOP") {
      CloseMatrix(line);
      if (!pending_comments_.empty()) {
        Fail(line.number,
             "COMMENT lines at the end of the covariance section, not followed by "
             "a matrix");
      }
      state_ = State::kAfterCovariance;
      return;
    }
    if (const auto kv = SplitKeyValue(line)) {
      if (kv->key == "EPOCH") {
        CloseMatrix(line);
        RequireEpoch(line, "covariance EPOCH", kv->value);
        matrix_ = OemCovariance{};
        matrix_.epoch = kv->value;
        for (std::size_t i = 0; i < pending_comments_.size(); ++i) {
          if (i > 0) matrix_.comment += '\n';
          matrix_.comment += pending_comments_[i];
        }
        pending_comments_.clear();
        matrix_open_ = true;
        matrix_count_ = 0;
        matrix_epoch_line_ = line.number;
      } else if (kv->key == "COV_REF_FRAME") {
        if (!matrix_open_ || matrix_count_ > 0 || !matrix_.ref_frame.empty()) {
          Fail(line.number,
               "COV_REF_FRAME must follow a covariance EPOCH, once, before the "
               "matrix values");
        }
        matrix_.ref_frame = kv->value;
      } else {
        Fail(line.number, fmt::format("unknown covariance keyword {} (502.0 table 5-4)", kv->key));
      }
      return;
    }
    if (line.text == "META_START" || line.text == "COVARIANCE_START" || line.text == "META_STOP") {
      Fail(line.number, fmt::format("missing COVARIANCE_STOP (COVARIANCE_START at line {}) "
                                    "before '{}'",
                                    block_start_line_, line.text));
    }
    if (!matrix_open_) {
      Fail(line.number, fmt::format("covariance values before any EPOCH: '{}'", line.text));
    }
    for (std::string_view token : SplitBlanks(line.text)) {
      const double value = Number(line, token);
      if (matrix_count_ == kLowerTriangleSize) {
        Fail(line.number, fmt::format("covariance matrix (EPOCH at line {}) has more than {} "
                                      "values",
                                      matrix_epoch_line_, kLowerTriangleSize));
      }
      matrix_.lower[matrix_count_++] = value;
    }
  }

  void AfterCovarianceLine(const SourceLine& line) {
    if (line.text == "META_START") {
      FinishSegment(line.number);
      StartSegment(line);
    } else if (line.text == "COVARIANCE_START") {
      StartCovariance(line);
    } else {
      Fail(line.number, fmt::format("expected META_START or the end of the message after "
                                    "COVARIANCE_STOP, got '{}'",
                                    line.text));
    }
  }

  std::vector<SourceLine> lines_;
  Oem oem_;
  State state_{State::kHeader};
  std::set<std::string> seen_;  // keywords of the current header or metadata block
  int block_start_line_{0};     // line of the current META_START or COVARIANCE_START
  int segment_start_line_{0};   // line of the current segment's META_START
  // Covariance section state.
  std::vector<std::string> pending_comments_;  // COMMENT lines for the next matrix
  bool matrix_open_{false};
  OemCovariance matrix_{};
  std::size_t matrix_count_{0};
  int matrix_epoch_line_{0};
};

}  // namespace

Oem ParseOemKvn(const std::string& text) { return Parser(text).Run(); }

}  // namespace lincov::reports
