# fsmh — clang-tidy configuration of the static-analysis gate (Debian clang-tidy 14).
# Used by tests/gate/run_gate.py (--config-file) over lib/ and can_dbc/ only;
# host code (sim_host/, port/, tests/) is outside the gate (misra_notes/README.md, D-01).
#
# Enabled: every check of the families below; the MISRA C++:2023 rule table
# (misra_notes/guidelines.csv) names the checks that enforce each rule.
#
# Disabled checks, one line each: "# -<check>: <justification>". The gate's
# self-test (gate: configuration documents every disabled check) fails if a
# check is disabled below without such a line, or a line names a check that
# is not disabled.
# -readability-identifier-length: formulas use the paper's symbols (u_e, a, j, v, du); names are reviewed, not length-counted (MISRA 5.10.1 is about form, not length)
# -modernize-use-trailing-return-type: a style choice with no safety content; MISRA C++:2023 has no rule on it
# -readability-magic-numbers: model formulas carry the paper's constants (1/2, 1/6, 27, ...) next to the equation they come from; MISRA C++:2023 has no magic-number rule
# -cppcoreguidelines-avoid-magic-numbers: alias of readability-magic-numbers (same reason)
# -bugprone-easily-swappable-parameters: the metric functions take the paper's argument lists (speeds, gaps); every argument is pinned by hand-computed tests (tests/lib/test_metrics.cpp), and strong types would change the public API
# -cppcoreguidelines-pro-bounds-constant-array-index: asks for gsl::at(); fsmh has no GSL, indices are bounded by loop conditions and ASan/UBSan + fuzzing check them (MISRA 4.1.3)
Checks: >-
  -*,
  clang-diagnostic-*,
  bugprone-*,
  cert-*,
  clang-analyzer-*,
  cppcoreguidelines-*,
  hicpp-*,
  misc-*,
  modernize-*,
  performance-*,
  portability-*,
  readability-*,
  google-runtime-int,
  google-readability-casting,
  google-explicit-constructor,
  google-build-using-namespace,
  google-global-names-in-headers,
  -readability-identifier-length,
  -modernize-use-trailing-return-type,
  -readability-magic-numbers,
  -cppcoreguidelines-avoid-magic-numbers,
  -bugprone-easily-swappable-parameters,
  -cppcoreguidelines-pro-bounds-constant-array-index
WarningsAsErrors: ''
FormatStyle: none
CheckOptions:
  - key: readability-function-cognitive-complexity.Threshold
    value: '25'
  - key: readability-implicit-bool-conversion.AllowPointerConditions
    value: 'false'
  - key: readability-implicit-bool-conversion.AllowIntegerConditions
    value: 'false'
  - key: misc-non-private-member-variables-in-classes.IgnoreClassesWithAllMemberVariablesBeingPublic
    value: 'true'
  - key: hicpp-multiway-paths-covered.WarnOnMissingElse
    value: 'true'
  - key: readability-braces-around-statements.ShortStatementLines
    value: '0'
  - key: hicpp-braces-around-statements.ShortStatementLines
    value: '0'
