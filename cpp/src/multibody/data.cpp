#include "neuromech/multibody/data.hpp"

#include <Simbody.h>

namespace neuromech {

Data::Data(const Model& model) {
    const int nu = model.nu(), nb = model.numBodies();
    state = model.defaultState();
    q = model.defaultQ();
    u = model.defaultU();
    M.setZero(nu, nu);
    bias.setZero(nu);
    gravity.setZero(nu);
    tau.setZero(nu);
    qdd.setZero(nu);
    markers.setZero(model.numMarkers(), 3);
    com.setZero();
    comVelocity.setZero();
    comJdotU.setZero();
    comJacobian.setZero(3, nu);
    sbMobForces.resize(nu);
    sbMobForces = 0;
    sbUdot.resize(nu);
    sbResidual.resize(nu);
    sbTmp.resize(nu);
    sbBodyForces.resize(model.matter().getNumBodies());
    sbGravityForces.resize(model.matter().getNumBodies());
    sbM.resize(nu, nu);
    for (int b = 1; b < nb; ++b) {
        sbComBodies.push_back(model.mobilizedBody(b).getMobilizedBodyIndex());
        sbComStations.push_back(SimTK::Vec3(model.bodyMassCenter(b).x(), model.bodyMassCenter(b).y(),
                                            model.bodyMassCenter(b).z()));
    }
    sbJSDotu.resize(static_cast<int>(sbComBodies.size()));
    // Start at the default pose and speeds.
    for (int i = 0; i < nu; ++i) {
        state.updQ()[model.stateQIndex(i)] = q[i];
        state.updU()[i] = u[i];
    }
    model.system().realize(state, SimTK::Stage::Velocity);
}

}  // namespace neuromech
