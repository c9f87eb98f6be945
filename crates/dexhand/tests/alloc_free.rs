//! The kinematic hot path allocates nothing: a counting global allocator fails the test if
//! forward kinematics, the Jacobian or its derivative touch the heap.

use dexhand::kinematics::{compute_jacobians, forward_kinematics, jacobian_derivative};
use dexhand::model::builtin::shadow_hand;
use dexhand::HandData;
use nalgebra::DMatrix;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn fk_jacobian_and_derivative_allocate_nothing() {
    let model = shadow_hand();
    let mut data = HandData::new(&model);
    let q = model.mid_range();
    let mut dj = DMatrix::zeros(15, 24);
    let mut djr = DMatrix::zeros(15, 24);
    // warm up
    forward_kinematics(&model, &mut data, &q).unwrap();
    compute_jacobians(&model, &mut data);
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for _ in 0..10 {
        forward_kinematics(&model, &mut data, &q).unwrap();
        compute_jacobians(&model, &mut data);
        for j in 0..24 {
            jacobian_derivative(&model, &data, j, &mut dj, Some(&mut djr));
        }
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(after - before, 0, "the kinematic hot path allocated");
}
