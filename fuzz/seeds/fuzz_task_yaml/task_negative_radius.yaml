tool: {diameter: 120}
starts: {list: [[0, -600, -100]]}
demonstrations: {file: ../../../examples/paper_demos.csv}
model: {type: ds2, sigma: 300, C: 16}
obstacles:
  - {type: sphere, center: [0, 0, 0], radius: -5}
