#pragma once
// libDAI's factor-graph text format (.fg), FORMAT.md section 5:
//
//   [# comment lines]
//   <number of factors>
//   per factor:  <k>  <k labels>  <k domain sizes>  <number of entries>  then "<index> <value>"
//   lines
//
// Tables list the FIRST variable fastest (the opposite of UAI) and only the non-zero entries
// need to be listed. Variables are identified by labels, arbitrary non-negative integers.

#include <cstddef>
#include <filesystem>
#include <istream>
#include <ostream>
#include <string>

#include "pgm/graph.hpp"

namespace pgm {

// Reads a .fg file. The labels become variables 0..n-1 in ascending label order, and each
// variable's name (FactorGraph::name) is its label in decimal. Factors stay in file order.
// Throws ParseError (file and line) on a malformed file: a label given two domain sizes, a label
// repeated in one factor, an entry index out of range or listed twice, a negative or non-finite
// value, a truncated file or trailing text. Tables that together would take more than
// `budget_bytes` throw MemoryBudgetError (naming the file and line) as soon as the domain sizes
// say so, before anything is allocated for them; each table is held once while reading.
FactorGraph read_libdai_fg(const std::filesystem::path& file,
                           std::size_t budget_bytes = kDefaultModelBudgetBytes);
// The same from a stream; `name` stands for the file in error messages.
FactorGraph read_libdai_fg_from(std::istream& in, const std::string& name,
                                std::size_t budget_bytes = kDefaultModelBudgetBytes);

// Writes `graph` as a .fg file, listing only the non-zero entries. The labels are the variable
// names when every name is a distinct non-negative integer (as read_libdai_fg leaves them), else
// the variable indices. The format has no variable list, so a variable in no factor is lost, and
// reading the file back numbers the variables in label order. The path version writes atomically.
void write_libdai_fg(std::ostream& out, const FactorGraph& graph);
void write_libdai_fg(const std::filesystem::path& file, const FactorGraph& graph);

}  // namespace pgm
