#include "drivers/dds/participant.h"

#include <string>

#include <gtest/gtest.h>

namespace burrow::drivers::dds {
namespace {

TEST(ParticipantConfigTest, XmlNamesInterfaceLikeUnitreeSdk) {
  const std::string xml = CycloneConfigXml(ParticipantConfig{1, "lo"});
  EXPECT_NE(xml.find("<NetworkInterface name=\"lo\" priority=\"default\" multicast=\"default\"/>"),
            std::string::npos)
      << xml;
  EXPECT_NE(xml.find("<Domain Id=\"any\">"), std::string::npos) << xml;
}

TEST(ParticipantConfigTest, XmlUsesAddressAttributeForIpv4) {
  const std::string xml = CycloneConfigXml(ParticipantConfig{0, "192.168.123.99"});
  EXPECT_NE(xml.find("<NetworkInterface address=\"192.168.123.99\""), std::string::npos) << xml;
}

TEST(ParticipantConfigTest, MissingInterfaceIsAClearErrorListingAlternatives) {
  try {
    CheckNetworkInterface("burrow-no-such-if0");
    FAIL() << "expected DdsError";
  } catch (const DdsError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("'burrow-no-such-if0' does not exist"), std::string::npos) << message;
    EXPECT_NE(message.find(" lo"), std::string::npos) << "should list the loopback interface: " << message;
  }
}

TEST(ParticipantConfigTest, UnknownAddressIsRejected) {
  EXPECT_THROW(CheckNetworkInterface("203.0.113.77"), DdsError);
}

TEST(ParticipantConfigTest, LoopbackExists) { EXPECT_NO_THROW(CheckNetworkInterface("lo")); }

// Fails before Cyclone starts, so no sockets are opened and nothing waits.
TEST(ParticipantConfigTest, ParticipantOnMissingInterfaceThrows) {
  EXPECT_THROW(Participant(ParticipantConfig{5, "burrow-no-such-if0"}), DdsError);
}

}  // namespace
}  // namespace burrow::drivers::dds
