//! The kinematics and dynamics never allocate after `Data::new` (counting allocator).

use climb::{Data, Model, Vec3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::common::alloc::allocations;
use crate::common::{random_config, repo};

#[test]
fn kinematics_and_dynamics_do_not_allocate() {
    for robot in ["robots/lemur.urdf", "robots/free_flyer.urdf"] {
        let model = Model::from_urdf_file(repo(robot)).unwrap();
        let mut data = Data::new(&model);
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let (base, q) = random_config(&model, &mut rng);
        let v = vec![0.3; model.nv()];
        let a = vec![-0.2; model.nv()];
        let g = Vec3::new(0.0, 0.0, -9.81);
        let link = model
            .link_id(model.end_effector_name(climb::model::EndEffectorId(0)))
            .unwrap();
        let mut j6 = nalgebra::DMatrix::zeros(6, model.nv());
        let (n, r) = allocations(|| -> climb::Result<()> {
            for _ in 0..10 {
                climb::update_kinematics(&model, &mut data, &base, &q, &g)?;
                climb::com_jacobian(&model, &mut data);
                climb::frame_jacobian(&model, &data, link, &mut j6);
                climb::mass_matrix(&model, &mut data);
                climb::bias_forces(&model, &mut data, &v, &g)?;
                climb::rnea(&model, &mut data, &v, &a, &g)?;
                climb::kinetic_energy(&model, &mut data, &v)?;
            }
            Ok(())
        });
        r.unwrap();
        assert_eq!(n, 0, "{robot}: {n} allocations in the algorithms");
        // The counter itself works.
        let (n, _) = allocations(|| vec![1u8; 10]);
        assert_eq!(n, 1);
    }
}

#[test]
fn contact_points_from_collision_geometry_do_not_allocate() {
    // Lemur without its sidecar: its fingertips touch where their sphere and rod meet the
    // hold; the mesh robot's end effector by its hull.
    let no_sidecar = climb::LoadOptions {
        auto_sidecar: false,
        ..Default::default()
    };
    for robot in [
        "robots/lemur.urdf",
        "tests/corpus/meshes/mesh_bot/urdf/mesh_bot.urdf",
    ] {
        let model = Model::from_urdf_file_with(repo(robot), &no_sidecar).unwrap();
        assert!(model
            .end_effectors()
            .iter()
            .all(|e| matches!(e.contact, climb::model::ContactGeometry::Support(_))));
        let mut data = Data::new(&model);
        data.set_contact_normals(
            model
                .end_effector_ids()
                .map(|e| (e, Vec3::new(0.2, -0.1, 1.0).normalize())),
        );
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (base, q) = random_config(&model, &mut rng);
        let g = Vec3::new(0.0, 0.0, -9.81);
        let (n, r) = allocations(|| -> climb::Result<()> {
            for _ in 0..10 {
                climb::update_kinematics(&model, &mut data, &base, &q, &g)?;
            }
            Ok(())
        });
        r.unwrap();
        assert_eq!(n, 0, "{robot}: {n} allocations");
    }
}
