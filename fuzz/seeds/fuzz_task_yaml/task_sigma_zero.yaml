tool: {diameter: 120}
starts: {list: [[0, -600, -100]]}
demonstrations: {file: ../../../examples/paper_demos.csv}
model: {type: ds2, sigma: 0, C: 16}
