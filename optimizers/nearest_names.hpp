// "Did you mean": the allowed names nearest to a name that is not one of them, as git and cargo
// suggest a command. Near: at most 2 edits (insertion, deletion, substitution, or transposition of
// two adjacent characters: the optimal-string-alignment Damerau-Levenshtein distance; Damerau,
// Communications of the ACM 7(3), 1964), fewer edits than the name has characters, or one name a prefix
// of the other of at least 3 characters. Case is ignored; a name over 64 characters gets no suggestion.
//
// It lives in optimizers/, the lowest layer that the schema validator, the kind and vehicle lookups,
// the optimizer registry and the command line may all include (docs/architecture.md#layers).
#pragma once

#include <string>
#include <vector>

namespace beamride::opt {

// The edit distance described above.
int edit_distance(const std::string& a, const std::string& b);

// The near allowed names, nearest first (ties in the order of `allowed`), at most three.
std::vector<std::string> nearest_names(const std::string& name, const std::vector<std::string>& allowed);

// " (did you mean \"flight\"?)", " (did you mean \"a\" or \"b\"?)", or "" when none is near.
std::string did_you_mean(const std::string& name, const std::vector<std::string>& allowed);

}  // namespace beamride::opt
