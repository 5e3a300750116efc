#pragma once
// Data files of verification/ compiled into the program (see src/judgement/embedded.cpp.in).
namespace vtol {
/// verification/paper_tables.csv: the paper's published Tables 2 and 3.
const char* embedded_paper_tables();
/// verification/errata.md: the errata ledger.
const char* embedded_errata();
}  // namespace vtol
