// The build id every rotortrim binary reports: "VERSION+GITREV", with
// "-dirty" when built from uncommitted changes ("VERSION+unknown" outside a
// git checkout). Workers send it in their hello, trimd stores it with every
// evaluation (`trimctl evals invalidate --build ID`), and every binary prints
// it for --version. Generated at each build (scripts/build_id.cmake).
#pragma once

namespace rotortrim {

const char* BuildId();

}  // namespace rotortrim
