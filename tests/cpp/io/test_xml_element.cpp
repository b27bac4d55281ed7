// Tests of xml_element.hpp: the property access the contact, muscle and coordinate-force readers
// share (trimmed text, numbers, 3-vectors, flags, the disabled test) and its messages, which name
// the file, line, type and element.
#include <gtest/gtest.h>

#include "../test_support.hpp"
#include "neuromech/io/xml_element.hpp"

using namespace neuromech;
using namespace neuromech::test;

TEST(XmlElement, TrimsNumbersVectorsAndFlags) {
    EXPECT_EQ(trimBlanks("  a b\t\r\n"), "a b");
    EXPECT_EQ(trimBlanks(" \n\t"), "");
    ModelSpec spec;
    spec.sourceFile = "m.osim";
    RawElementSpec raw;
    raw.type = "HuntCrossleyForce";
    raw.name = "heel";
    raw.line = 12;
    raw.xml = R"(<HuntCrossleyForce name="heel"><stiffness> 2e6 </stiffness><empty></empty>
        <location>0.1 -0.02  3</location><appliesForce>true</appliesForce>
        <bad>12abc</bad><huge>1e999</huge><short>1 2</short></HuntCrossleyForce>)";
    pugi::xml_document doc;
    const XmlElement e = parseRawElement(doc, raw, spec);
    EXPECT_EQ(e.where, "m.osim:12: HuntCrossleyForce 'heel'");
    EXPECT_EQ(e.text("stiffness"), "2e6");
    EXPECT_EQ(e.text("missing"), "");
    EXPECT_EQ(e.number("stiffness", 0.0), 2e6);
    EXPECT_EQ(e.number("empty", 7.5), 7.5);  // OpenSim's unset optional property
    EXPECT_EQ(e.number("missing", -1.0), -1.0);
    EXPECT_EQ(e.vec3("location"), Eigen::Vector3d(0.1, -0.02, 3));
    EXPECT_EQ(e.vec3("missing"), Eigen::Vector3d::Zero());
    EXPECT_TRUE(e.flag("appliesForce", false));
    EXPECT_TRUE(e.flag("missing", true));
    EXPECT_FALSE(e.disabled());
    EXPECT_EQ(thrownMessage<std::invalid_argument>([&] { e.number("bad", 0.0); }),
              "m.osim:12: HuntCrossleyForce 'heel': <bad> holds '12abc', not a number");
    EXPECT_CONTAINS(thrownMessage<std::invalid_argument>([&] { e.number("huge", 0.0); }),
                    "<huge> must be finite, found 1e999");
    EXPECT_CONTAINS(thrownMessage<std::invalid_argument>([&] { e.vec3("short"); }),
                    "<short> holds '1 2', not three numbers");
    // Disabled either way OpenSim writes it; a file-less spec says <model>.
    for (const char* off :
         {"<appliesForce>false</appliesForce>", "<isDisabled>true</isDisabled>"}) {
        raw.xml = std::string("<HuntCrossleyForce>") + off + "</HuntCrossleyForce>";
        pugi::xml_document d;
        EXPECT_TRUE(parseRawElement(d, raw, ModelSpec()).disabled()) << off;
        EXPECT_EQ(parseRawElement(d, raw, ModelSpec()).where,
                  "<model>:12: HuntCrossleyForce 'heel'");
    }
    raw.xml = "<unclosed";
    pugi::xml_document d;
    EXPECT_CONTAINS(thrownMessage<std::invalid_argument>([&] { parseRawElement(d, raw, spec); }),
                    "m.osim:12: HuntCrossleyForce 'heel': cannot parse the element's XML");
}
