// Tests of the .osim reader (osim_reader.hpp): a small inline model read field by field, the
// reference models' contents, the 3.x layout against the 4.x file of the same model, and bad
// inputs, each an std::invalid_argument naming the element and its line.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "../test_support.hpp"
#include "neuromech/io/osim_reader.hpp"
#include "neuromech/multibody/kinematics.hpp"

using namespace neuromech;
using namespace neuromech::test;

namespace {

// A valid two-body model using most of what the reader understands (format 40000).
const std::string kValid = R"(<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <Model name="arm">
    <gravity>0 -9.81 0</gravity>
    <Ground name="ground"/>
    <credits>tests</credits>
    <BodySet>
      <objects>
        <Body name="upper">
          <mass>2.5</mass>
          <mass_center>0 -0.15 0.01</mass_center>
          <inertia>0.02 0.004 0.019 0.0001 0 -0.0002</inertia>
        </Body>
        <Body name="lower">
          <mass>1.25</mass>
          <mass_center>0 -0.12 0</mass_center>
          <inertia>0.01 0.002 0.01 0 0 0</inertia>
        </Body>
      </objects>
    </BodySet>
    <JointSet>
      <objects>
        <PinJoint name="shoulder">
          <socket_parent_frame>ground_offset</socket_parent_frame>
          <socket_child_frame>/bodyset/upper</socket_child_frame>
          <coordinates>
            <Coordinate name="shoulder_flex">
              <default_value>0.25</default_value>
              <range>-1.5 3</range>
              <clamped>true</clamped>
            </Coordinate>
          </coordinates>
          <frames>
            <PhysicalOffsetFrame name="ground_offset">
              <socket_parent>/ground</socket_parent>
              <translation>0 1.4 0</translation>
              <orientation>0 0 0.1</orientation>
            </PhysicalOffsetFrame>
          </frames>
        </PinJoint>
        <CustomJoint name="elbow">
          <socket_parent_frame>upper_offset</socket_parent_frame>
          <socket_child_frame>/bodyset/lower</socket_child_frame>
          <coordinates>
            <Coordinate name="elbow_flex"><default_value>0.5</default_value></Coordinate>
          </coordinates>
          <frames>
            <PhysicalOffsetFrame name="upper_offset">
              <socket_parent>/bodyset/upper</socket_parent>
              <translation>0 -0.3 0</translation>
            </PhysicalOffsetFrame>
          </frames>
          <SpatialTransform>
            <TransformAxis name="rotation1">
              <coordinates>elbow_flex</coordinates>
              <axis>0 0 1</axis>
              <LinearFunction name="function"><coefficients>1 0</coefficients></LinearFunction>
            </TransformAxis>
            <TransformAxis name="rotation2"><axis>1 0 0</axis></TransformAxis>
            <TransformAxis name="rotation3"><axis>0 1 0</axis></TransformAxis>
            <TransformAxis name="translation1">
              <coordinates>elbow_flex</coordinates>
              <axis>1 0 0</axis>
              <function>
                <SimmSpline name="f">
                  <x>-1 0 1 2</x>
                  <y>0.001 0 0.002 0.004</y>
                </SimmSpline>
              </function>
            </TransformAxis>
            <TransformAxis name="translation2"><axis>0 1 0</axis><Constant><value>-0.01</value></Constant></TransformAxis>
            <TransformAxis name="translation3"><axis>0 0 1</axis></TransformAxis>
          </SpatialTransform>
        </CustomJoint>
      </objects>
    </JointSet>
    <MarkerSet>
      <objects>
        <Marker name="wrist">
          <socket_parent_frame>/bodyset/lower</socket_parent_frame>
          <location>0.01 -0.25 0</location>
        </Marker>
      </objects>
    </MarkerSet>
  </Model>
</OpenSimDocument>
)";

// Replaces the single occurrence of `from` in `text` (failing loudly if it is not unique).
std::string edit(std::string text, const std::string& from, const std::string& to) {
    const auto k = text.find(from);
    if (k == std::string::npos || text.find(from, k + 1) != std::string::npos)
        throw std::logic_error("test edit: '" + from + "' is not a unique substring");
    return text.replace(k, from.size(), to);
}

// 1-based line of the first occurrence of `what` in `text`.
int lineOf(const std::string& text, const std::string& what) {
    const auto k = text.find(what);
    if (k == std::string::npos) throw std::logic_error("test: '" + what + "' not found");
    int line = 1;
    for (size_t i = 0; i < k; ++i) line += text[i] == '\n';
    return line;
}

// The message of the std::invalid_argument thrown while reading and building `xml`.
std::string loadError(const std::string& xml, OsimReadOptions opt = {}) {
    return thrownMessage<std::invalid_argument>(
        [&] { Model::build(readOsimString(xml, "bad.osim", opt)); });
}

std::string at(const std::string& xml, const std::string& element) {
    return "bad.osim:" + std::to_string(lineOf(xml, element)) + ":";
}

}  // namespace

TEST(OsimReader, ReadsEveryFieldOfASmallModel) {
    const ModelSpec s = readOsimString(kValid, "arm.osim");
    EXPECT_EQ(s.name, "arm");
    EXPECT_EQ(s.sourceFile, "arm.osim");
    EXPECT_EQ(s.formatVersion, 40000);
    EXPECT_EQ(s.gravity, Eigen::Vector3d(0, -9.81, 0));
    EXPECT_TRUE(s.warnings.empty());
    ASSERT_EQ(s.bodies.size(), 2u);
    EXPECT_EQ(s.bodies[0].name, "upper");
    EXPECT_EQ(s.bodies[0].mass, 2.5);
    EXPECT_EQ(s.bodies[0].massCenter, Eigen::Vector3d(0, -0.15, 0.01));
    EXPECT_EQ(s.bodies[0].inertia[0], 0.02);
    EXPECT_EQ(s.bodies[0].inertia[3], 0.0001);
    EXPECT_EQ(s.bodies[0].inertia[5], -0.0002);
    EXPECT_EQ(s.bodies[1].line, lineOf(kValid, "<Body name=\"lower\">"));

    ASSERT_EQ(s.joints.size(), 2u);
    const JointSpec& sh = s.joints[0];
    EXPECT_EQ(sh.type, JointType::Pin);
    EXPECT_EQ(sh.line, lineOf(kValid, "<PinJoint"));
    EXPECT_EQ(sh.parentFrame.body, "ground");
    EXPECT_EQ(sh.parentFrame.translation, Eigen::Vector3d(0, 1.4, 0));
    EXPECT_EQ(sh.parentFrame.orientation, Eigen::Vector3d(0, 0, 0.1));
    EXPECT_EQ(sh.childFrame.body, "upper");
    EXPECT_TRUE(sh.childFrame.translation.isZero());
    ASSERT_EQ(sh.coordinates.size(), 1u);
    EXPECT_EQ(sh.coordinates[0].name, "shoulder_flex");
    EXPECT_EQ(sh.coordinates[0].defaultValue, 0.25);
    EXPECT_EQ(sh.coordinates[0].rangeMin, -1.5);
    EXPECT_EQ(sh.coordinates[0].rangeMax, 3.0);
    EXPECT_TRUE(sh.coordinates[0].clamped);
    EXPECT_FALSE(sh.coordinates[0].locked);
    EXPECT_TRUE(sh.coordinates[0].rotational);

    const JointSpec& el = s.joints[1];
    EXPECT_EQ(el.type, JointType::Custom);
    EXPECT_EQ(el.parentFrame.body, "upper");
    EXPECT_EQ(el.parentFrame.translation, Eigen::Vector3d(0, -0.3, 0));
    EXPECT_EQ(el.spatialTransform[0].coordinates, std::vector<std::string>{"elbow_flex"});
    EXPECT_EQ(el.spatialTransform[0].axis, Eigen::Vector3d(0, 0, 1));
    EXPECT_EQ(el.spatialTransform[0].function.type, FunctionSpec::Type::Linear);
    EXPECT_EQ(el.spatialTransform[1].function.type, FunctionSpec::Type::Constant);
    EXPECT_EQ(el.spatialTransform[3].function.type, FunctionSpec::Type::SimmSpline);
    EXPECT_EQ(el.spatialTransform[3].function.y, (std::vector<double>{0.001, 0, 0.002, 0.004}));
    EXPECT_EQ(el.spatialTransform[4].function.value, -0.01);
    EXPECT_TRUE(el.coordinates[0].rotational);  // it drives a rotation axis

    ASSERT_EQ(s.markers.size(), 1u);
    EXPECT_EQ(s.markers[0].body, "lower");
    EXPECT_EQ(s.markers[0].location, Eigen::Vector3d(0.01, -0.25, 0));
}

TEST(OsimReader, SmallModelPlacesItsMarkerWhereTheFileSays) {
    // Hand-composed: ground offset (0, 1.4, 0) rotated 0.1 about z, shoulder Rz(q1), elbow at
    // (0, -0.3, 0) on the upper arm, then Rz(q2) and translation (spline(q2), -0.01, 0).
    ModelPtr m = Model::build(readOsimString(kValid));
    Data d(*m);
    const double q1 = 0.4, q2 = 1.0;  // spline knot: translation1 = 0.002 exactly
    setPosition(*m, d, Eigen::Vector2d(q1, q2));
    computeMarkerPositions(*m, d);
    auto Rz = [](double a) {
        return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    };
    const Eigen::Matrix3d R1 = Rz(0.1 + q1);
    const Eigen::Vector3d elbow = Eigen::Vector3d(0, 1.4, 0) + R1 * Eigen::Vector3d(0, -0.3, 0);
    const Eigen::Vector3d lowerOrigin = elbow + R1 * Eigen::Vector3d(0.002, -0.01, 0);
    const Eigen::Vector3d wrist = lowerOrigin + R1 * Rz(q2) * Eigen::Vector3d(0.01, -0.25, 0);
    EXPECT_LT((d.markers.row(0).transpose() - wrist).norm(), 1e-15) << d.markers;
    EXPECT_EQ(m->defaultQ(), Eigen::Vector2d(0.25, 0.5));
}

TEST(OsimReader, ForcesAndControllersItDoesNotApplyAreNamedInWarnings) {
    // A force element no module applies (here a PointToPointSpring, which OpenSim applies) and
    // a controller of the file each give a warning with its line, in strict mode too; disabled
    // elements and actuators, which apply nothing without a control, give none.
    const std::string xml = edit(kValid, "  </Model>", R"(    <ForceSet>
      <objects>
        <PointToPointSpring name="elbow_spring">
          <socket_body1>/bodyset/upper</socket_body1><socket_body2>/bodyset/lower</socket_body2>
          <stiffness>100</stiffness><rest_length>0.3</rest_length>
        </PointToPointSpring>
        <CoordinateLimitForce name="elbow_limit"><coordinate>elbow_flex</coordinate>
        </CoordinateLimitForce>
        <SpringGeneralizedForce name="off_spring">
          <appliesForce>false</appliesForce><coordinate>elbow_flex</coordinate>
        </SpringGeneralizedForce>
        <CoordinateActuator name="reserve"><coordinate>elbow_flex</coordinate></CoordinateActuator>
      </objects>
      <groups/>
    </ForceSet>
    <ControllerSet>
      <objects>
        <PrescribedController name="driver"/>
      </objects>
    </ControllerSet>
  </Model>)");
    const ModelSpec spec = readOsimString(xml, "forces.osim");
    ASSERT_EQ(spec.warnings.size(), 2u);
    EXPECT_EQ(spec.forces.size(), 4u);  // all kept for the modules that read them
    const std::string l1 = "forces.osim:" + std::to_string(lineOf(xml, "<PointToPointSpring"));
    EXPECT_EQ(spec.warnings[0].rfind(
                  l1 + ": <PointToPointSpring> 'elbow_spring' is kept but not applied", 0),
              0u)
        << spec.warnings[0];
    EXPECT_NE(spec.warnings[0].find("OpenSim applies it"), std::string::npos);
    const std::string l2 = "forces.osim:" + std::to_string(lineOf(xml, "<PrescribedController"));
    EXPECT_EQ(spec.warnings[1].rfind(l2 + ": <PrescribedController> 'driver' is not run", 0), 0u)
        << spec.warnings[1];
    // The shared reference models apply everything they hold.
    for (const char* name : {kGait2392, kGait10dof, "gait2d/2D_gait.osim", "arm26/arm26.osim"}) {
        NM_REQUIRE_SPEC(ref, name);
        EXPECT_TRUE(ref->warnings.empty()) << name << ": " << ref->warnings.front();
    }
}

TEST(OsimReader, ReferenceModelsHaveTheExpectedContents) {
    NM_REQUIRE_SPEC(g23, kGait2392);
    EXPECT_EQ(g23->bodies.size(), 12u);
    EXPECT_EQ(g23->joints.size(), 12u);
    EXPECT_EQ(g23->forces.size(), 92u);  // the 92 Thelen2003 muscles
    EXPECT_TRUE(g23->warnings.empty()) << g23->warnings.front();
    ModelPtr m23 = Model::build(*g23);
    EXPECT_EQ(m23->nq(), 23);
    EXPECT_NEAR(m23->totalMass(), 75.1646, 1e-9);  // sum of the <mass> entries in the file
    EXPECT_EQ(m23->coordinateNames().front(), "pelvis_tilt");
    EXPECT_EQ(m23->coordinateNames().back(), "lumbar_rotation");
    EXPECT_NEAR(m23->defaultQ()[m23->coordinateIndex("pelvis_ty")], 0.95, 1e-15);
    EXPECT_FALSE(m23->coordinateIsRotational()[m23->coordinateIndex("pelvis_tx")]);
    EXPECT_TRUE(m23->coordinateIsRotational()[m23->coordinateIndex("knee_angle_r")]);
    EXPECT_NEAR(m23->rangeMax()[m23->coordinateIndex("knee_angle_r")], 0.17453293, 1e-15);

    NM_REQUIRE_SPEC(g10, kGait10dof);
    ModelPtr m10 = Model::build(*g10);
    EXPECT_EQ(m10->nq(), 10);
    EXPECT_EQ(m10->numMarkers(), 39);
    EXPECT_EQ(g10->forces.size(), 18u);
    EXPECT_EQ(m10->coordinateNames(),
              (std::vector<std::string>{"pelvis_tilt", "pelvis_tx", "pelvis_ty", "hip_flexion_r",
                                        "knee_angle_r", "ankle_angle_r", "hip_flexion_l",
                                        "knee_angle_l", "ankle_angle_l", "lumbar_extension"}));
}

TEST(OsimReader, LegacyFormat30000MatchesThe40000FileOfTheSameModel) {
    NM_REQUIRE_MODEL(m4, kGait10dof);
    NM_REQUIRE_MODEL(m3, "legacy/gait10dof18musc_subject01_v30000.osim");
    ASSERT_EQ(m3->coordinateNames(), m4->coordinateNames());
    ASSERT_EQ(m3->markerNames(), m4->markerNames());
    EXPECT_NEAR(m3->totalMass(), m4->totalMass(), 1e-9);
    Data d3(*m3), d4(*m4);
    std::mt19937 rng(3);
    for (int t = 0; t < 3; ++t) {
        const Eigen::VectorXd q = randomPose(*m4, rng);
        setPosition(*m3, d3, q);
        setPosition(*m4, d4, q);
        computeMarkerPositions(*m3, d3);
        computeMarkerPositions(*m4, d4);
        // The two files differ in one number: the 3.x file's ground_pelvis translation3 is a
        // constant 0.02 m (ground z), the 4.x file's is 0. Everything else matches, up to the
        // 6-significant-digit rounding of the 3.x upgrade (as OpenSim's), i.e. < 1e-7 m.
        const Eigen::RowVector3d shift(0, 0, 0.02);
        EXPECT_LT((d3.markers - (d4.markers.rowwise() + shift)).cwiseAbs().maxCoeff(), 1e-7);
        for (int b = 1; b < m4->numBodies(); ++b) {
            const int b3 = m3->bodyIndex(m4->bodyNames()[b]);
            const Eigen::Isometry3d X3 = calcBodyTransform(*m3, d3, b3),
                                    X4 = calcBodyTransform(*m4, d4, b);
            EXPECT_LT((X3.linear() - X4.linear()).cwiseAbs().maxCoeff(), 1e-12)
                << m4->bodyNames()[b];
            EXPECT_LT(
                (X3.translation() - X4.translation() - shift.transpose()).cwiseAbs().maxCoeff(),
                1e-7)
                << m4->bodyNames()[b];
        }
    }
}

TEST(OsimReaderErrors, MissingFileIsNamed) {
    EXPECT_CONTAINS(
        thrownMessage<std::invalid_argument>([] { readOsim("/nonexistent/dir/model.osim"); }),
        "cannot open model file '/nonexistent/dir/model.osim'");
}

TEST(OsimReaderErrors, TruncatedXml) {
    const std::string xml = kValid.substr(0, kValid.find("<MarkerSet>") + 20);
    const std::string e = loadError(xml);
    EXPECT_CONTAINS(e, "bad.osim:");
    EXPECT_CONTAINS(e, "XML parse error");
    EXPECT_CONTAINS(loadError(""), "the file is empty");
}

TEST(OsimReaderErrors, NonOpenSimRootElement) {
    const std::string xml = "<?xml version=\"1.0\"?>\n<Scene>\n  <Model name=\"x\"/>\n</Scene>\n";
    const std::string e = loadError(xml);
    EXPECT_CONTAINS(e, "bad.osim:2:");
    EXPECT_CONTAINS(e, "root element is <Scene>");
    const std::string noModel =
        "<?xml version=\"1.0\"?>\n<OpenSimDocument Version=\"40000\">\n  "
        "<Foo/>\n</OpenSimDocument>\n";
    const std::string e2 = loadError(noModel);
    EXPECT_CONTAINS(e2, "bad.osim:2:");
    EXPECT_CONTAINS(e2, "<OpenSimDocument> holds no <Model>");
}

TEST(OsimReaderErrors, UnknownJointType) {
    const std::string xml =
        edit(edit(kValid, "<PinJoint name=\"shoulder\">", "<FooJoint name=\"shoulder\">"),
             "</PinJoint>", "</FooJoint>");
    const std::string e = loadError(xml);
    EXPECT_CONTAINS(e, at(xml, "<FooJoint"));
    EXPECT_CONTAINS(e, "joint <FooJoint> 'shoulder' has unsupported type <FooJoint>");
    EXPECT_CONTAINS(e, "PinJoint");  // lists the supported types
}

TEST(OsimReaderErrors, JointReferringToAMissingBody) {
    const std::string xml = edit(kValid, "<socket_child_frame>/bodyset/lower</socket_child_frame>",
                                 "<socket_child_frame>/bodyset/forearm</socket_child_frame>");
    const std::string e = loadError(xml);
    EXPECT_CONTAINS(e, at(xml, "<CustomJoint"));
    EXPECT_CONTAINS(e, "joint 'elbow' child frame");
    EXPECT_CONTAINS(e, "'/bodyset/forearm'");
    // An offset frame attached to a missing body.
    const std::string xml2 = edit(kValid, "<socket_parent>/bodyset/upper</socket_parent>",
                                  "<socket_parent>/bodyset/humerus</socket_parent>");
    const std::string e2 = loadError(xml2);
    EXPECT_CONTAINS(e2, at(xml2, "<PhysicalOffsetFrame name=\"upper_offset\">"));
    EXPECT_CONTAINS(e2, "'/bodyset/humerus'");
    // A marker on a missing body.
    const std::string xml3 = edit(
        kValid, "<socket_parent_frame>/bodyset/lower</socket_parent_frame>\n          <location>",
        "<socket_parent_frame>/bodyset/hand</socket_parent_frame>\n          <location>");
    const std::string e3 = loadError(xml3);
    EXPECT_CONTAINS(e3, at(xml3, "<Marker name=\"wrist\">"));
    EXPECT_CONTAINS(e3, "marker 'wrist'");
    EXPECT_CONTAINS(e3, "/bodyset/hand");
}

TEST(OsimReaderErrors, TransformAxisReferringToAMissingCoordinate) {
    // The axes use 'elbow_flexion' (a misspelling) while the joint defines 'elbow_flex'. As in
    // OpenSim, an axis creates the coordinate it names, so the error is the defined coordinate
    // that no axis uses; the message names both.
    std::string xml = kValid;
    for (int k = 0; k < 2; ++k)
        xml.replace(xml.find("<coordinates>elbow_flex</coordinates>"), 37,
                    "<coordinates>elbow_flexion</coordinates>");
    const std::string e = loadError(xml);
    EXPECT_CONTAINS(e, at(xml, "<CustomJoint"));
    EXPECT_CONTAINS(e,
                    "joint 'elbow' defines coordinate 'elbow_flex' but no transform axis uses it");
    EXPECT_CONTAINS(e, "'elbow_flexion'");
}

TEST(OsimReaderErrors, TransformAxisFunctionErrorsNameTheAxis) {
    const std::string xml = edit(kValid, "<x>-1 0 1 2</x>", "<x>-1 0 2 1</x>");
    const std::string e = loadError(xml);
    EXPECT_CONTAINS(e, at(xml, "<SimmSpline"));
    EXPECT_CONTAINS(e, "joint 'elbow' translation1");
    EXPECT_CONTAINS(e, "strictly increasing");
    const std::string xml2 =
        edit(kValid, "<coefficients>1 0</coefficients>", "<coefficients>1 zero</coefficients>");
    EXPECT_CONTAINS(loadError(xml2), at(xml2, "<coefficients>1 zero") +
                                         " element <coefficients> should hold numbers");
}

TEST(OsimReaderErrors, NanMass) {
    const std::string xml = edit(kValid, "<mass>1.25</mass>", "<mass>nan</mass>");
    const std::string e = loadError(xml);
    EXPECT_CONTAINS(e, at(xml, "<Body name=\"lower\">"));
    EXPECT_CONTAINS(e, "body 'lower' has mass nan");
}

TEST(OsimReaderErrors, NegativeMass) {
    const std::string xml = edit(kValid, "<mass>1.25</mass>", "<mass>-1.25</mass>");
    const std::string e = loadError(xml);
    EXPECT_CONTAINS(e, at(xml, "<Body name=\"lower\">"));
    EXPECT_CONTAINS(e, "body 'lower' has mass -1.25");
    EXPECT_CONTAINS(e, ">= 0");
}

TEST(OsimReaderErrors, NonPositiveDefiniteInertia) {
    const std::string xml = edit(kValid, "<inertia>0.01 0.002 0.01 0 0 0</inertia>",
                                 "<inertia>0.01 0.01 0.01 0.02 0 0</inertia>");  // eigenvalue -0.01
    const std::string e = loadError(xml);
    EXPECT_CONTAINS(e, at(xml, "<Body name=\"lower\">"));
    EXPECT_CONTAINS(e, "body 'lower' has an inertia that is not positive semi-definite");
    const std::string xml2 =
        edit(kValid, "<inertia>0.01 0.002 0.01 0 0 0</inertia>", "<inertia>0.01 0.002</inertia>");
    EXPECT_CONTAINS(loadError(xml2), "body 'lower' <inertia> should hold 6 numbers");
}

TEST(OsimReaderErrors, InertiaViolatingTheTriangleInequality) {
    const std::string xml =
        edit(kValid, "<inertia>0.01 0.002 0.01 0 0 0</inertia>",
             "<inertia>0.01 0.002 0.02 0 0 0</inertia>");  // 0.01 + 0.002 < 0.02
    const std::string e = loadError(xml);
    EXPECT_CONTAINS(e, at(xml, "<Body name=\"lower\">"));
    EXPECT_CONTAINS(e, "body 'lower' has principal moments");
    EXPECT_CONTAINS(e, "triangle inequality");
}

TEST(OsimReaderErrors, DuplicateBodyNames) {
    // A third body, named like the first.
    const std::string xml = edit(kValid, "      </objects>\n    </BodySet>",
                                 "        <Body name=\"upper\"><mass>1</mass></Body>\n"
                                 "      </objects>\n    </BodySet>");
    const std::string e = loadError(xml);
    EXPECT_CONTAINS(e, at(xml, "<Body name=\"upper\"><mass>1"));
    EXPECT_CONTAINS(e, "duplicate body name 'upper'");
}

TEST(OsimReaderErrors, FormatVersionBefore30000) {
    const std::string xml = edit(kValid, "Version=\"40000\"", "Version=\"20302\"");
    const std::string e = loadError(xml);
    EXPECT_CONTAINS(e, at(xml, "<OpenSimDocument"));
    EXPECT_CONTAINS(e, "format version 20302");
    EXPECT_CONTAINS(e, "30000");
    // Newer than known: an error when strict, a warning otherwise.
    const std::string newer = edit(kValid, "Version=\"40000\"", "Version=\"50000\"");
    EXPECT_CONTAINS(loadError(newer), "format version 50000 is newer");
    OsimReadOptions lax;
    lax.strict = false;
    const ModelSpec s = readOsimString(newer, "bad.osim", lax);
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_CONTAINS(s.warnings[0], "50000");
}

TEST(OsimReaderErrors, UnknownElementUnderModel) {
    const std::string xml = edit(kValid, "    <credits>tests</credits>\n",
                                 "    <credits>tests</credits>\n    <FooSet name=\"extras\"/>\n");
    const std::string e = loadError(xml);
    EXPECT_CONTAINS(e, at(xml, "<FooSet"));
    EXPECT_CONTAINS(e, "unknown element <FooSet> 'extras' in <Model>");
    EXPECT_CONTAINS(e, "strict=False");
    OsimReadOptions lax;
    lax.strict = false;
    const ModelSpec s = readOsimString(xml, "bad.osim", lax);
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_CONTAINS(s.warnings[0], at(xml, "<FooSet"));
    EXPECT_CONTAINS(s.warnings[0], "unknown element <FooSet> 'extras'");
    // Everything else is still read.
    ModelPtr m = Model::build(s);
    EXPECT_EQ(m->nq(), 2);
    EXPECT_EQ(m->numMarkers(), 1);
}

TEST(OsimReaderErrors, BadNumbersNameTheElement) {
    const std::string xml =
        edit(kValid, "<mass_center>0 -0.12 0</mass_center>", "<mass_center>0 -0.12</mass_center>");
    const std::string e = loadError(xml);
    EXPECT_CONTAINS(e, at(xml, "<mass_center>0 -0.12</mass_center>"));
    EXPECT_CONTAINS(e, "<mass_center> should hold 3 numbers, found 2");
    const std::string xml2 = edit(kValid, "<clamped>true</clamped>", "<clamped>maybe</clamped>");
    EXPECT_CONTAINS(loadError(xml2),
                    at(xml2, "<clamped>") + " element <clamped> should be true or false");
}

TEST(OsimModelInput, WrongSizeQAndUnknownNames) {
    ModelPtr m = Model::build(readOsimString(kValid));
    Data d(*m);
    const std::string e =
        thrownMessage<std::invalid_argument>([&] { setPosition(*m, d, Eigen::VectorXd::Zero(3)); });
    EXPECT_CONTAINS(e, "q has size 3 but the model expects 2");
    EXPECT_CONTAINS(thrownMessage<std::out_of_range>([&] { m->coordinateIndex("wrist_flex"); }),
                    "no coordinate named 'wrist_flex'");
    EXPECT_CONTAINS(thrownMessage<std::out_of_range>([&] { m->bodyIndex("hand"); }),
                    "no body named 'hand'");
    EXPECT_CONTAINS(thrownMessage<std::out_of_range>([&] { m->markerIndex("elbow"); }),
                    "no marker named 'elbow'");
}
