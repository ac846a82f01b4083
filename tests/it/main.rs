mod bad_inputs;
mod muscle_opensim;
mod pinocchio;
mod reference;
mod smoke;
mod urdf_corpus;
