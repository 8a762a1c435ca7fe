tool: {diameter: 120}
starts: {list: [[0, -600, -100]]}
demonstrations: {file: ../../../examples/no_such_demos.csv}
model: {type: ds2, sigma: 300, C: 16}
