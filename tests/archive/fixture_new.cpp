// Self-test fixture: operator new and delete. The check must reject it (new-delete).
namespace fsmh_fixture {

int* new_int(int v) { return new int(v); }

void delete_int(int* p) noexcept { delete p; }

}  // namespace fsmh_fixture
