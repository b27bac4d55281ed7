#include "neuromech/multibody/model_spec.hpp"

namespace neuromech {

int ModelSpec::findBody(const std::string& name) const {
    for (size_t i = 0; i < bodies.size(); ++i)
        if (bodies[i].name == name) return static_cast<int>(i);
    return -1;
}

CoordinateSpec* ModelSpec::findCoordinate(const std::string& name) {
    for (auto& j : joints)
        for (auto& c : j.coordinates)
            if (c.name == name) return &c;
    return nullptr;
}
const CoordinateSpec* ModelSpec::findCoordinate(const std::string& name) const {
    return const_cast<ModelSpec*>(this)->findCoordinate(name);
}

}  // namespace neuromech
