// JUnit XML for a gate report, the format Jenkins (junit step), GitLab (artifacts:reports:junit)
// and GitHub Actions reporters read:
//
//   <testsuites name="carbench gate" tests=N failures=F errors=E>
//     <testsuite name=GROUP tests failures errors skipped="0" time="0">   one per suite/sweep/group
//       <testcase classname="GROUP.CASE" name=METRIC time="0">          one per case and metric
//         <failure type="regressed|criteria_failed" message="expected ..., actual ...">details</failure>
//         <error type="missing" message="...">                          a missing case or metric
//       </testcase>
//       <system-out>warnings</system-out>
//     </testsuite>
//   </testsuites>
#pragma once

#include <string>
#include <string_view>

#include "batch/gate.h"

namespace carbench::batch {

// Escapes text for XML attribute values and character data (& < > " ', newlines and tabs as
// character references in attributes; other control characters, which XML 1.0 cannot carry,
// become '?').
std::string xmlEscape(std::string_view text, bool attribute = true);

std::string junitXml(const GateReport& report);

}  // namespace carbench::batch
