// Bad input: every problem found names the JSON path, what was expected and what was found.
// The CLI prints all of them and exits with status 2, before anything is written.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace beamride::studies {

struct InputIssue {
  std::string path;      // JSON pointer, e.g. "/variants/2/optimizer/algorithm"; "" for the document
  std::string expected;  // e.g. "a number > 0"
  std::string found;     // e.g. "-1"
  std::string to_string() const;
};

class InputError : public std::runtime_error {
 public:
  InputError(std::string source, std::vector<InputIssue> issues);
  InputError(std::string source, InputIssue issue);
  const std::string& source() const { return source_; }  // file name or "command line"
  const std::vector<InputIssue>& issues() const { return issues_; }

 private:
  std::string source_;
  std::vector<InputIssue> issues_;
};

}  // namespace beamride::studies
