mod muscle_opensim;
mod pinocchio;
mod smoke;
mod urdf_corpus;
