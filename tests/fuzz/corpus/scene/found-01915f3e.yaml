# uµ
    pgi: vsco-r
    lip: yes
