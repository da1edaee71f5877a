#pragma once
// Answer files: the key figures of one experiment, compared in CTest with a committed copy (as
// SUNDIALS compares its examples' .out files). One entry a line:
//
//   # comment
//   slope = -1.0213 ; digits 4        a number that must agree to 4 significant digits
//   energy_balance_max = 2.3e-09 ; order   a number at integration-error level: same decade ± 1
//   min_D = -1.8e-09 ; below 1e-08    a number that is zero but for integration error: |x| ≤ 1e-8
//   verdict.theorem2 = holds          text, compared exactly
//
// A change that moves a reproduced claim changes its figures or its verdict, fails the suite, and
// has to update the committed file knowingly.
#include <string>
#include <vector>

namespace hinfcon::reports {

struct Answer {
  enum class Kind { kDigits, kOrder, kBelow, kText };
  std::string key;
  Kind kind = Kind::kDigits;
  double value = 0.0;
  int digits = 4;    // kDigits: significant digits that must agree
  double bound = 0.0;  // kBelow: |value| ≤ bound
  std::string text;  // kText
};

class AnswerFile {
 public:
  // Numbers printed with digits + 2 significant digits, so that the file shows what is compared.
  void number(const std::string& key, double value, int digits);
  void order(const std::string& key, double value);
  // A quantity that is zero in exact arithmetic and integration error here: the file shows the
  // measured value and the bound its magnitude must stay under.
  void below(const std::string& key, double value, double bound);
  void text(const std::string& key, const std::string& value);

  const std::vector<Answer>& entries() const { return entries_; }
  std::string to_text(const std::string& header) const;
  // Throws ConfigError("<source>:<line>: …") for a malformed line or a repeated key.
  static AnswerFile parse(const std::string& text, const std::string& source);

 private:
  void add(Answer a);
  std::vector<Answer> entries_;
};

// Whether `got` agrees with `expected` under the expected entry's rule: kDigits, both rounded to
// `digits` significant digits differ by at most one unit in the last place
// (|a − b| ≤ 10^(e − digits + 1), e = floor(log10 max(|a|, |b|))); kOrder, |log10(a / b)| ≤ 1
// (both zero, or both below 1e-300, agree); kBelow, |got| ≤ the expected bound; kText, equal
// strings.
bool agrees(const Answer& expected, const Answer& got);

// One line per disagreement: "key: expected 1.234 (4 digits), got 1.240"; keys missing on either
// side are disagreements too. Empty when the files agree.
std::vector<std::string> compare_answers(const AnswerFile& expected, const AnswerFile& got);

}  // namespace hinfcon::reports
