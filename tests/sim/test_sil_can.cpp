// The SocketCAN transports (host_sim/src/sil/transport_can.cpp) on a machine
// that may have no CAN at all: the transport table lists them where <linux/can.h>
// exists, and refuse bad options and a missing interface with errors that
// name the transport and the interface. Their flights over vcan are tested
// in the QEMU guest (make test-can, docs/can.md).
#include <cstring>
#include <stdexcept>
#include <string>

#include "adcs_sim/sil/transport.hpp"
#include "env_test_support.hpp"

using namespace adcs::sim::sil;

namespace
{

bool registered(const std::string &name)
{
    for (const auto &n : transport_names()) {
        if (n == name) {
            return true;
        }
    }
    return false;
}

void test_registered(void **)
{
#if defined(__linux__)
    assert_true(registered("can"));
    assert_true(registered("canfd"));
#endif
}

template <typename E> std::string error_of(const std::string &name, const TransportOptions &o)
{
    try {
        (void)make_transport(name, o);
    } catch (const E &e) {
        return e.what();
    }
    fail_msg("make_transport(%s) did not throw", name.c_str());
    return {};
}

void test_missing_interface(void **)
{
    if (!registered("can")) {
        return;
    }
    TransportOptions o;
    o.device = "adcsnocan9";
    for (const char *name : {"can", "canfd"}) {
        const std::string what = error_of<TransportError>(name, o);
        assert_non_null(std::strstr(what.c_str(), name));
        assert_non_null(std::strstr(what.c_str(), "'adcsnocan9'"));
        assert_non_null(std::strstr(what.c_str(), "docs/can.md"));
    }
}

void test_bad_options(void **)
{
    if (!registered("can")) {
        return;
    }
    TransportOptions o;
    o.device = "an-interface-name-longer-than-ifnamsiz";
    assert_non_null(std::strstr(error_of<std::invalid_argument>("can", o).c_str(), "too long"));
    TransportOptions p;
    p.device = "vcan0";
    p.extra["can.firmware"] = "sideways";
    assert_non_null(
        std::strstr(error_of<std::invalid_argument>("canfd", p).c_str(), "'child' or 'external'"));
}

} // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_registered),
        cmocka_unit_test(test_missing_interface),
        cmocka_unit_test(test_bad_options),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
