// Export of an LmiProblem in SDPA sparse format (.dat-s), readable by CSDP, SDPA, SeDuMi,
// MOSEK, ... so that any SDP solver can solve exactly the instance Ipopt solved.
//
// SDPA's problem is   minimize cᵀy  subject to  Σ_j y_j F_j − F_0 ⪰ 0
// (CSDP calls it the dual and reports cᵀy as its "dual objective"). The LMI blocks
// F_k(x) ⪯ −m_k I map to it with y = x, c = the LMI objective, and, block by block,
//   SDPA F_j = −F_kj,   SDPA F_0 = F_k0 + m_k I   (m_k = margin for strict blocks, else 0).
// One SDPA block per LMI block, in order; entries are written with 17 significant digits.
//
// Thread safety: pure function; writes only to `out`.
#pragma once

#include <ostream>

#include "hinfmc/synthesis/lmi.hpp"

namespace hinfmc::synthesis {

/// Writes `lmi` with strict blocks shifted by `margin` (use the SolverOptions::margin of the
/// solve being reproduced).
void write_sdpa(const LmiProblem& lmi, double margin, std::ostream& out);

}  // namespace hinfmc::synthesis
