// fsmh-sim — a sweep's case list, shared between the requests made from it. A study's settings
// (and a sweep, the one-setting study) each run a copy of the study's request; with a plain vector
// every copy copied the list (the paper grid's 7.3 MB, into fresh pages: on a virtual machine about
// 3 % of the FSM's paper sweep on one thread, all of it before the first case). Copies of a CaseList
// share one immutable vector; a change to a shared list copies it first (copy on write), so no
// request ever sees another's edits. Host only.
#pragma once

#include <atomic>
#include <cstddef>
#include <initializer_list>
#include <memory>
#include <utility>
#include <vector>

#include "fsmh_sim/case.hpp"

namespace fsmh_sim {

class CaseList {
public:
    using value_type = CaseSpec;
    using const_iterator = std::vector<CaseSpec>::const_iterator;

    CaseList() = default;
    // Implicit on purpose: a CaseList stands where the requests held a std::vector<CaseSpec>.
    CaseList(std::vector<CaseSpec> cases)  // NOLINT(google-explicit-constructor)
        : cases_(std::make_shared<std::vector<CaseSpec>>(std::move(cases))) {}
    CaseList(std::initializer_list<CaseSpec> cases)
        : cases_(std::make_shared<std::vector<CaseSpec>>(cases)) {}

    /// The cases (an empty vector for an empty list); valid until this list is changed or destroyed.
    const std::vector<CaseSpec>& vector() const { return cases_ ? *cases_ : no_cases(); }
    operator const std::vector<CaseSpec>&() const { return vector(); }  // NOLINT(google-explicit-constructor)

    std::size_t size() const { return vector().size(); }
    bool empty() const { return vector().empty(); }
    const CaseSpec& operator[](std::size_t k) const { return vector()[k]; }
    const_iterator begin() const { return vector().begin(); }
    const_iterator end() const { return vector().end(); }

    void push_back(const CaseSpec& c) { own().push_back(c); }
    void reserve(std::size_t n) { own().reserve(n); }
    void clear() { cases_.reset(); }

    /// Whether two lists share one vector (copies of each other, neither changed since).
    bool shares_with(const CaseList& other) const { return cases_ != nullptr && cases_ == other.cases_; }

private:
    static const std::vector<CaseSpec>& no_cases() {
        static const std::vector<CaseSpec> kEmpty;
        return kEmpty;
    }
    /// The vector, this list's own: copied first if another list shares it.
    std::vector<CaseSpec>& own() {
        if (!cases_) {
            cases_ = std::make_shared<std::vector<CaseSpec>>();
        } else if (cases_.use_count() > 1) {
            cases_ = std::make_shared<std::vector<CaseSpec>>(*cases_);
        } else {
            // The last other owner may have let go on another thread: its reads happen before our
            // writes (use_count() itself is a relaxed load).
            std::atomic_thread_fence(std::memory_order_acquire);
        }
        return *cases_;
    }
    std::shared_ptr<std::vector<CaseSpec>> cases_;
};

}  // namespace fsmh_sim
