// SPDX-License-Identifier: BSD-3-Clause
//
// The SOM+/KnowRob vocabulary somkb writes and reads: namespaces, the class
// and property IRIs of semantic maps (perceptions, dimensions, parts, joints,
// trajectories, map membership) and somkb's own terms (evidence, captures).
// Every producer and reader takes its IRIs from here; no other file spells them.
//
// Thread safety: constants and pure functions only.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

// Compile-time IRI concatenation (undefined at the end of this header).
#define SOMKB_KR(local) "http://knowrob.org/kb/knowrob.owl#" local
#define SOMKB_SO(local) "http://somkb.org/ontology#" local

namespace somkb::som::vocab {

// Namespaces.
inline constexpr std::string_view kKnowrob = SOMKB_KR("");
inline constexpr std::string_view kSomkb = SOMKB_SO("");
inline constexpr std::string_view kRdf = "http://www.w3.org/1999/02/22-rdf-syntax-ns#";
inline constexpr std::string_view kRdfs = "http://www.w3.org/2000/01/rdf-schema#";
inline constexpr std::string_view kOwl = "http://www.w3.org/2002/07/owl#";
inline constexpr std::string_view kXsd = "http://www.w3.org/2001/XMLSchema#";
inline constexpr std::string_view kUnit = "http://qudt.org/vocab/unit#";
inline constexpr std::string_view kQudt = "http://qudt.org/schema/qudt#";
inline constexpr std::string_view kComputable = "http://knowrob.org/kb/computable.owl#";

// RDF, RDFS, OWL, XSD terms used by the writer.
inline constexpr std::string_view kRdfType = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type";
inline constexpr std::string_view kRdfsLabel = "http://www.w3.org/2000/01/rdf-schema#label";
inline constexpr std::string_view kOwlNamedIndividual =
    "http://www.w3.org/2002/07/owl#NamedIndividual";
inline constexpr std::string_view kXsdFloat = "http://www.w3.org/2001/XMLSchema#float";
inline constexpr std::string_view kXsdDouble = "http://www.w3.org/2001/XMLSchema#double";
inline constexpr std::string_view kUnitMeter = "http://qudt.org/vocab/unit#Meter";

// Classes (KnowRob).
inline constexpr std::string_view kSemanticEnvironmentMap = SOMKB_KR("SemanticEnvironmentMap");
inline constexpr std::string_view kSemanticMapPerception = SOMKB_KR("SemanticMapPerception");
inline constexpr std::string_view kTouchPerception = SOMKB_KR("TouchPerception");
inline constexpr std::string_view kRotationMatrix3D = SOMKB_KR("RotationMatrix3D");
inline constexpr std::string_view kTimePoint = SOMKB_KR("TimePoint");
inline constexpr std::string_view kHingedJoint = SOMKB_KR("HingedJoint");
inline constexpr std::string_view kPrismaticJoint = SOMKB_KR("PrismaticJoint");
inline constexpr std::string_view kVector = SOMKB_KR("Vector");
inline constexpr std::string_view kTrajectory = SOMKB_KR("Trajectory");
inline constexpr std::string_view kPoint3D = SOMKB_KR("Point3D");
inline constexpr std::string_view kPointOnTrajectory = SOMKB_KR("PointOnTrajectory");
inline constexpr std::string_view kCamera = SOMKB_KR("Camera");

// Perceptions and the detection chain (S graph).
inline constexpr std::string_view kObjectActedOn = SOMKB_KR("objectActedOn");
inline constexpr std::string_view kEventOccursAt = SOMKB_KR("eventOccursAt");
inline constexpr std::string_view kStartTime = SOMKB_KR("startTime");
inline constexpr std::string_view kLatestDetectionOfObject = SOMKB_KR("latestDetectionOfObject");
inline constexpr std::string_view kPreviousDetectionOfObject =
    SOMKB_KR("previousDetectionOfObject");

// Dimensions: KnowRob's x is depth, y width, z height (metres when untyped).
inline constexpr std::string_view kDepthOfObject = SOMKB_KR("depthOfObject");
inline constexpr std::string_view kWidthOfObject = SOMKB_KR("widthOfObject");
inline constexpr std::string_view kHeightOfObject = SOMKB_KR("heightOfObject");

// Maps and parts.
inline constexpr std::string_view kDescribedInMap = SOMKB_KR("describedInMap");
inline constexpr std::string_view kProperPhysicalParts = SOMKB_KR("properPhysicalParts");
inline constexpr std::string_view kPathToCadModel = SOMKB_KR("pathToCadModel");
inline constexpr std::string_view kLinkToMapFile = SOMKB_KR("linkToMapFile");

// Articulation, as ias_semantic_map.owl and knowrob.owl name it.
inline constexpr std::string_view kHingedTo = SOMKB_KR("hingedTo");
inline constexpr std::string_view kPrismaticallyConnectedTo = SOMKB_KR("prismaticallyConnectedTo");
inline constexpr std::string_view kConnectedToRigidly = SOMKB_KR("connectedTo-Rigidly");
inline constexpr std::string_view kMinJointValue = SOMKB_KR("minJointValue");
inline constexpr std::string_view kMaxJointValue = SOMKB_KR("maxJointValue");
inline constexpr std::string_view kTurnRadius = SOMKB_KR("turnRadius");
inline constexpr std::string_view kOrigin = SOMKB_KR("origin");  // a hinge's point on its axis
inline constexpr std::string_view kDirection = SOMKB_KR("direction");
inline constexpr std::string_view kVectorX = SOMKB_KR("vectorX");
inline constexpr std::string_view kVectorY = SOMKB_KR("vectorY");
inline constexpr std::string_view kVectorZ = SOMKB_KR("vectorZ");
inline constexpr std::string_view kOpeningTrajectory = SOMKB_KR("openingTrajectory");
inline constexpr std::string_view kPointOnTrajectoryProp = SOMKB_KR("pointOnTrajectory");
inline constexpr std::string_view kFirstPointOnTrajectory = SOMKB_KR("firstPointOnTrajectory");
inline constexpr std::string_view kXCoord = SOMKB_KR("xCoord");
inline constexpr std::string_view kYCoord = SOMKB_KR("yCoord");
inline constexpr std::string_view kZCoord = SOMKB_KR("zCoord");

// somkb's own terms (KnowRob has none for these).
inline constexpr std::string_view kSomkbJointParent = SOMKB_SO("jointParent");  // the fixed body
inline constexpr std::string_view kSomkbJointChild = SOMKB_SO("jointChild");    // the moving part
inline constexpr std::string_view kSomkbConfidence = SOMKB_SO("confidence");    // 0..1, xsd:double
inline constexpr std::string_view kSomkbEvidence = SOMKB_SO("evidence");        // what supports it
inline constexpr std::string_view kSomkbMapTransform = SOMKB_SO("mapTransform");
inline constexpr std::string_view kSomkbFrameName = SOMKB_SO("frameName");
inline constexpr std::string_view kSomkbTransform = SOMKB_SO("Transform");

// Captures and their registration, as `somkb import` records them.
inline constexpr std::string_view kSomkbRgbdCapture = SOMKB_SO("RgbdCapture");
inline constexpr std::string_view kSomkbRegistrationPair = SOMKB_SO("RegistrationPair");
inline constexpr std::string_view kSomkbCaptureFolder = SOMKB_SO("captureFolder");
inline constexpr std::string_view kSomkbCaptureKind = SOMKB_SO("captureKind");
inline constexpr std::string_view kSomkbViewCount = SOMKB_SO("viewCount");
inline constexpr std::string_view kSomkbSkippedViewCount = SOMKB_SO("skippedViewCount");
inline constexpr std::string_view kSomkbUsedCamera = SOMKB_SO("usedCamera");
inline constexpr std::string_view kSomkbProducedMap = SOMKB_SO("producedMap");
inline constexpr std::string_view kSomkbImportSeconds = SOMKB_SO("importSeconds");
inline constexpr std::string_view kSomkbFocalLengthX = SOMKB_SO("focalLengthX");
inline constexpr std::string_view kSomkbFocalLengthY = SOMKB_SO("focalLengthY");
inline constexpr std::string_view kSomkbPrincipalPointX = SOMKB_SO("principalPointX");
inline constexpr std::string_view kSomkbPrincipalPointY = SOMKB_SO("principalPointY");
inline constexpr std::string_view kSomkbImageWidth = SOMKB_SO("imageWidth");
inline constexpr std::string_view kSomkbImageHeight = SOMKB_SO("imageHeight");
inline constexpr std::string_view kSomkbIntrinsicsSource = SOMKB_SO("intrinsicsSource");
inline constexpr std::string_view kSomkbVoxelSize = SOMKB_SO("voxelSize");
inline constexpr std::string_view kSomkbMergeVoxelSize = SOMKB_SO("mergeVoxelSize");
inline constexpr std::string_view kSomkbMinDepth = SOMKB_SO("minDepth");
inline constexpr std::string_view kSomkbMaxDepth = SOMKB_SO("maxDepth");
inline constexpr std::string_view kSomkbOutlierNeighbours = SOMKB_SO("outlierNeighbours");
inline constexpr std::string_view kSomkbOutlierStddev = SOMKB_SO("outlierStddev");
inline constexpr std::string_view kSomkbMlsRadius = SOMKB_SO("mlsRadius");
inline constexpr std::string_view kSomkbLoopClosure = SOMKB_SO("loopClosure");
inline constexpr std::string_view kSomkbUsedPoseGuess = SOMKB_SO("usedPoseGuess");
inline constexpr std::string_view kSomkbRegisteredPairCount = SOMKB_SO("registeredPairCount");
inline constexpr std::string_view kSomkbLoopPairCount = SOMKB_SO("loopPairCount");
inline constexpr std::string_view kSomkbMeanInlierRmse = SOMKB_SO("meanInlierRmse");
inline constexpr std::string_view kSomkbAbsoluteTrajectoryError =
    SOMKB_SO("absoluteTrajectoryError");
inline constexpr std::string_view kSomkbTrajectoryFile = SOMKB_SO("trajectoryFile");
inline constexpr std::string_view kSomkbPartOfCapture = SOMKB_SO("partOfCapture");
inline constexpr std::string_view kSomkbViewIndex = SOMKB_SO("viewIndex");
inline constexpr std::string_view kSomkbSourceFile = SOMKB_SO("sourceFile");
inline constexpr std::string_view kSomkbSourceView = SOMKB_SO("sourceView");
inline constexpr std::string_view kSomkbTargetView = SOMKB_SO("targetView");
inline constexpr std::string_view kSomkbRegistrationFitness = SOMKB_SO("registrationFitness");
inline constexpr std::string_view kSomkbRegistrationInlierRmse = SOMKB_SO("registrationInlierRmse");
inline constexpr std::string_view kSomkbRegistrationOverlap = SOMKB_SO("registrationOverlap");
inline constexpr std::string_view kSomkbRegistrationAccepted = SOMKB_SO("registrationAccepted");

// The object-based cognitive map of a floor (cogmap): places joined by doors,
// each with its objects; KnowRob's classes (Office, Corridor, Kitchen,
// RoomInAConstruction, Place, Door) type them, the probabilistic parts are somkb's.
inline constexpr std::string_view kPlace = SOMKB_KR("Place");
inline constexpr std::string_view kRoomInAConstruction = SOMKB_KR("RoomInAConstruction");
inline constexpr std::string_view kDoor = SOMKB_KR("Door");
inline constexpr std::string_view kSomkbCognitiveMap = SOMKB_SO("CognitiveMap");
inline constexpr std::string_view kSomkbPlaceInMap = SOMKB_SO("placeInMap");  // place -> map
inline constexpr std::string_view kSomkbPlaceCategory =
    SOMKB_SO("placeCategory");  // decided, literal
inline constexpr std::string_view kSomkbCategoryHypothesis = SOMKB_SO("CategoryHypothesis");
inline constexpr std::string_view kSomkbHasCategoryHypothesis = SOMKB_SO("categoryHypothesis");
inline constexpr std::string_view kSomkbCategory = SOMKB_SO("category");  // literal category name
inline constexpr std::string_view kSomkbVisitCount = SOMKB_SO("visitCount");
inline constexpr std::string_view kSomkbInPlace = SOMKB_SO("inPlace");        // object -> place
inline constexpr std::string_view kSomkbObjectType = SOMKB_SO("objectType");  // recogniser's type
inline constexpr std::string_view kSomkbPositionCovariance =
    SOMKB_SO("positionCovariance");  // "xx xy xz yy yz zz", m^2, map frame
inline constexpr std::string_view kSomkbObservationCount = SOMKB_SO("observationCount");
inline constexpr std::string_view kSomkbConnectsPlace = SOMKB_SO("connectsPlace");  // door -> place
inline constexpr std::string_view kSomkbPlaceLeftOfDoor = SOMKB_SO("placeLeftOfDoor");
inline constexpr std::string_view kSomkbPlaceRightOfDoor = SOMKB_SO("placeRightOfDoor");
inline constexpr std::string_view kSomkbDoorEndA = SOMKB_SO("doorEndA");  // Point3D, map frame
inline constexpr std::string_view kSomkbDoorEndB = SOMKB_SO("doorEndB");
inline constexpr std::string_view kSomkbPlaceVisit = SOMKB_SO("PlaceVisit");
inline constexpr std::string_view kSomkbVisitedPlace = SOMKB_SO("visitedPlace");
inline constexpr std::string_view kSomkbVisitIndex = SOMKB_SO("visitIndex");
inline constexpr std::string_view kSomkbVisitStart = SOMKB_SO("visitStart");  // s, xsd:double
inline constexpr std::string_view kSomkbVisitEnd = SOMKB_SO("visitEnd");
inline constexpr std::string_view kSomkbVisitOutcome = SOMKB_SO("visitOutcome");
inline constexpr std::string_view kSomkbEnteredThrough = SOMKB_SO("enteredThrough");  // a door
inline constexpr std::string_view kSomkbBestMatch = SOMKB_SO("bestMatch");  // place matched best
inline constexpr std::string_view kSomkbMatchScore = SOMKB_SO("matchScore");
inline constexpr std::string_view kSomkbMatchMargin = SOMKB_SO("matchMargin");
inline constexpr std::string_view kSomkbRecognised = SOMKB_SO("recognised");  // xsd:boolean
// Relations between two objects of a place (3-D distance, azimuth and
// elevation in the place frame) with their covariance Bel1 and existence Bel2.
inline constexpr std::string_view kSomkbObjectRelation = SOMKB_SO("ObjectRelation");
inline constexpr std::string_view kSomkbRelationFrom = SOMKB_SO("relationFrom");          // object
inline constexpr std::string_view kSomkbRelationTo = SOMKB_SO("relationTo");              // object
inline constexpr std::string_view kSomkbRelationDistance = SOMKB_SO("relationDistance");  // m
inline constexpr std::string_view kSomkbRelationAzimuth = SOMKB_SO("relationAzimuth");    // rad
inline constexpr std::string_view kSomkbRelationElevation = SOMKB_SO("relationElevation");
inline constexpr std::string_view kSomkbRelationCovariance =
    SOMKB_SO("relationCovariance");  // "dd da de aa ae ee" over (distance, azimuth, elevation)
// The cognitive map's place that a SOM+ map (knowrob:SemanticEnvironmentMap)
// describes: place -> map.
inline constexpr std::string_view kSomkbDescribedBy = SOMKB_SO("describedBy");
// The map's mesh, as the import's mesh stage records it (the glb itself is
// knowrob:pathToCadModel of the map).
inline constexpr std::string_view kSomkbMeshFile = SOMKB_SO("meshFile");  // OBJ, PLY copies
inline constexpr std::string_view kSomkbTriangleCount = SOMKB_SO("triangleCount");
inline constexpr std::string_view kSomkbMeshFromCapture = SOMKB_SO("meshFromCapture");
inline constexpr std::string_view kSomkbTextured = SOMKB_SO("textured");
// Axis-aligned bounds of the mesh in the map frame (m, xsd:double).
inline constexpr std::string_view kSomkbBoundsMinX = SOMKB_SO("boundsMinX");
inline constexpr std::string_view kSomkbBoundsMinY = SOMKB_SO("boundsMinY");
inline constexpr std::string_view kSomkbBoundsMinZ = SOMKB_SO("boundsMinZ");
inline constexpr std::string_view kSomkbBoundsMaxX = SOMKB_SO("boundsMaxX");
inline constexpr std::string_view kSomkbBoundsMaxY = SOMKB_SO("boundsMaxY");
inline constexpr std::string_view kSomkbBoundsMaxZ = SOMKB_SO("boundsMaxZ");

// The 16 matrix elements of a RotationMatrix3D, row-major: m00, m01, ..., m33.
inline constexpr std::array<std::string_view, 16> kMatrixElements = {
    SOMKB_KR("m00"), SOMKB_KR("m01"), SOMKB_KR("m02"), SOMKB_KR("m03"),
    SOMKB_KR("m10"), SOMKB_KR("m11"), SOMKB_KR("m12"), SOMKB_KR("m13"),
    SOMKB_KR("m20"), SOMKB_KR("m21"), SOMKB_KR("m22"), SOMKB_KR("m23"),
    SOMKB_KR("m30"), SOMKB_KR("m31"), SOMKB_KR("m32"), SOMKB_KR("m33")};

// Full IRIs from a namespace and a local name.
inline std::string Knowrob(std::string_view local) {
  return std::string(kKnowrob) + std::string(local);
}
inline std::string Somkb(std::string_view local) {
  return std::string(kSomkb) + std::string(local);
}

// Seconds as KnowRob prints them in timepoint names: integral values without
// a fraction, others in the shortest form that reads back to the same double.
std::string FormatSeconds(double seconds);
// knowrob:timepoint_<FormatSeconds(seconds)>.
std::string TimePointIri(double seconds);
// The seconds a timepoint IRI (...#timepoint_1377777000.5) encodes; nullopt
// when the IRI is not one.
std::optional<double> SecondsOfTimePoint(std::string_view iri);

// The part of an IRI after its last '#' or '/' (the whole IRI when none).
std::string_view LocalName(std::string_view iri);

}  // namespace somkb::som::vocab

#undef SOMKB_KR
#undef SOMKB_SO
