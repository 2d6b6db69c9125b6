coevo_add_gtest(coevo_certificate_tests SOURCES stability_test.cpp light_touch_test.cpp network_test.cpp
                reduced_test.cpp reduced_prepare_test.cpp search_test.cpp methods_test.cpp design_callback_test.cpp
                LABELS unit)
# The shared reference instances (/work/shared/reference): the small one in the default suite,
# the medium one's full-LMI and bounded-real rows (minutes) by hand, label slow.
coevo_add_gtest(coevo_certificate_reference_tests SOURCES reference_test.cpp
                LABELS unit LIBS nlohmann_json::nlohmann_json)
coevo_add_gtest(coevo_certificate_slow_tests SOURCES slow_test.cpp reference_slow_test.cpp
                LABELS slow LIBS nlohmann_json::nlohmann_json)
