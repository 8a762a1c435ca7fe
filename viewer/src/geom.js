// Small conversions from the page's data to three.js, shared by the scene and the perception drawing.
import * as THREE from 'three';

// A point of the data as a 3-vector (2-D data lie in z = 0).
export const v3 = (p) => new THREE.Vector3(p[0], p[1], p.length > 2 ? p[2] : 0);

// The orientation of a rotation matrix given by rows (as the data write it).
export function quaternionOfRows(R) {
  const m = new THREE.Matrix4().set(R[0][0], R[0][1], R[0][2], 0, R[1][0], R[1][1], R[1][2], 0,
                                    R[2][0], R[2][1], R[2][2], 0, 0, 0, 0, 1);
  return new THREE.Quaternion().setFromRotationMatrix(m);
}
