law: !!str ergun
label: !custom x
steps: !!int 3
"quoted key": 1
été: 2
