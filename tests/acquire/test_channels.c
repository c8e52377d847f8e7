/* Channel tables: SI conversion factors from the documented formula, every
 * malformed table rejected with file, line and column. */
#include "acq_util.h"

FBS_TEST(channels_parse_and_convert)
{
    fbs_ctx *ctx;
    REQUIRE(fbs_ctx_create(&ctx) == FBS_OK);
    const char *p = acq_path("good.csv");
    REQUIRE(acq_write_text(p, "# a comment line\n"
                              "channel,name,role,dof,sensitivity,unit,full_scale_v\n"
                              "3,\"seat, left\",response,seat:-z,100,g,10\n"
                              "1,hammer,force,frame:z,2.25,N,\n"
                              "2,frame acc,response,frame:x,10.2,m/s^2,5\n"
                              "\n"
                              "4,spare,ignore,,,,\n") == 0);
    fbs_channel_table *t = NULL;
    REQUIRE_OK(ctx, fbs_channel_table_load(ctx, p, &t));
    REQUIRE(fbs_channel_table_count(t) == 4);
    const fbs_channel_info *c1 = fbs_channel_table_get(t, 0), *c2 = fbs_channel_table_get(t, 1),
                           *c3 = fbs_channel_table_get(t, 2), *c4 = fbs_channel_table_get(t, 3);
    CHECK_INT_EQ(c1->channel, 1);
    CHECK_INT_EQ(c1->role, FBS_ROLE_FORCE);
    CHECK_STR_EQ(c1->dof, "frame:z");
    CHECK(isnan(c1->full_scale_v));
    CHECK_REL(c1->to_si, 1000.0 / 2.25, 1e-15); /* volts to N */
    CHECK_REL(c2->to_si, 5.0 * 1000.0 / 10.2, 1e-15);
    CHECK_STR_EQ(c3->name, "seat, left");
    CHECK_STR_EQ(c3->dof, "seat:z");
    CHECK_INT_EQ(c3->sign, -1);
    CHECK_INT_EQ(c3->unit, FBS_UNIT_G);
    CHECK_REL(c3->to_si, -10.0 * 1000.0 / 100.0 * 9.80665, 1e-15);
    CHECK_INT_EQ(c3->line, 3);
    CHECK_INT_EQ(c4->role, FBS_ROLE_IGNORE);
    /* written and read back */
    const char *p2 = acq_path("written.csv");
    fbs_channel_info rows[4] = {*c1, *c2, *c3, *c4};
    REQUIRE_OK(ctx, fbs_channel_table_write(ctx, p2, rows, 4));
    fbs_channel_table *t2 = NULL;
    REQUIRE_OK(ctx, fbs_channel_table_load(ctx, p2, &t2));
    for (size_t i = 0; i < 4; i++) {
        CHECK_STR_EQ(fbs_channel_table_get(t2, i)->name, fbs_channel_table_get(t, i)->name);
        CHECK_STR_EQ(fbs_channel_table_get(t2, i)->dof, fbs_channel_table_get(t, i)->dof);
        CHECK(fbs_channel_table_get(t2, i)->to_si == fbs_channel_table_get(t, i)->to_si);
    }
    fbs_channel_table_destroy(t2);
    /* the same table as spreadsheets write it: byte-order mark and CR LF, or
     * semicolons with decimal commas */
    static const char *const dialects[2] = {
        "\xEF\xBB\xBF" "# a comment line\r\nchannel,name,role,dof,sensitivity,unit,full_scale_v\r\n"
        "3,\"seat, left\",response,seat:-z,100,g,10\r\n1,hammer,force,frame:z,2.25,N,\r\n"
        "2,frame acc,response,frame:x,10.2,m/s^2,5\r\n4,spare,ignore,,,,\r\n",
        "\xEF\xBB\xBF" "channel;name;role;dof;sensitivity;unit;full_scale_v\n"
        "3;seat, left;response;seat:-z;100;g;10\n1;hammer;force;frame:z;2,25;N;\n"
        "2;frame acc;response;frame:x;10,2;m/s^2;5\n4;spare;ignore;;;;\n"};
    for (int d = 0; d < 2; d++) {
        const char *pd = acq_path(d ? "semicolon.csv" : "bom_crlf.csv");
        REQUIRE(acq_write_text(pd, dialects[d]) == 0);
        fbs_channel_table *td = NULL;
        REQUIRE_OK(ctx, fbs_channel_table_load(ctx, pd, &td));
        REQUIRE(fbs_channel_table_count(td) == 4);
        for (size_t i = 0; i < 4; i++) {
            const fbs_channel_info *a = fbs_channel_table_get(td, i), *b = fbs_channel_table_get(t, i);
            CHECK_STR_EQ(a->name, b->name);
            CHECK_STR_EQ(a->dof, b->dof);
            CHECK_INT_EQ(a->role, b->role);
            CHECK(a->to_si == b->to_si || (isnan(a->to_si) && isnan(b->to_si)));
        }
        fbs_channel_table_destroy(td);
    }
    fbs_channel_table_destroy(t);
    fbs_ctx_destroy(ctx);
}

FBS_TEST(channels_bad_tables)
{
    fbs_ctx *ctx;
    REQUIRE(fbs_ctx_create(&ctx) == FBS_OK);
    static const struct {
        const char *text;
        const char *want[3];
    } cases[] = {
        {"channel,name,role,dof,sensitivity,unit,full_scale_v\n1,h,force,frame:z,2,N,\n2,a,response,seat:z,10,ft/s^2,\n",
         {":3:", "column 6 (unit)", "unknown unit 'ft/s^2'"}},
        {"channel,name,role,dof,sensitivity,unit,full_scale_v\n1,h,force,frame:z,0,N,\n",
         {":2:", "column 5 (sensitivity)", "positive"}},
        {"channel,name,role,dof,sensitivity,unit,full_scale_v\n1,h,hammer,frame:z,2,N,\n",
         {":2:", "column 3 (role)", "unknown role 'hammer'"}},
        {"channel,name,role,dof,sensitivity,unit,full_scale_v\n1,h,force,frame:q,2,N,\n",
         {":2:", "column 4 (dof)", "frame:q"}},
        {"channel,name,role,dof,sensitivity,unit,full_scale_v\n1,h,force,frame:z,2,N,\n1,a,response,seat:z,10,g,\n",
         {":3:", "channel 1", "line 2"}},
        {"channel,name,role,dof,sensitivity,unit,full_scale_v\n1,h,force,frame:z,2,N,\n3,a,response,seat:z,10,g,\n",
         {"channel 2 has no row", "", ""}},
        {"channel,name,role,dof,sensitivity,unit\n1,h,force,frame:z,2,N\n", {":1:", "full_scale_v", ""}},
        {"channel,name,role,dof,sensitivity,unit,full_scale_v\n1,h,force,frame:z,2,N,-5\n",
         {":2:", "column 7 (full_scale_v)", ""}},
        {"channel,name,role,dof,sensitivity,unit,full_scale_v\n1,h,force,frame:z,2,m/s,\n",
         {":2:", "force channel needs unit N", ""}},
        {"channel,name,role,dof,sensitivity,unit,full_scale_v\n1,\"h,force,frame:z,2,N,\n",
         {"CSV syntax error", "", ""}},
        {"channel,name,role,dof,sensitivity,unit,full_scale_v\n1,h,force,frame:z,2,N\n", {":2:", "6 fields", ""}},
        {"", {"empty channel table", "", ""}},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *p = acq_path("bad.csv");
        REQUIRE(acq_write_text(p, cases[i].text) == 0);
        fbs_channel_table *t = NULL;
        fbs_status st = fbs_channel_table_load(ctx, p, &t);
        CHECK_INT_EQ(st, FBS_ERR_FORMAT);
        CHECK(t == NULL);
        CHECK(strstr(fbs_ctx_message(ctx), "bad.csv") != NULL);
        for (int k = 0; k < 3; k++)
            if (*cases[i].want[k] && !strstr(fbs_ctx_message(ctx), cases[i].want[k]))
                FBS__TFAIL("case %zu: message '%s' lacks '%s'", i, fbs_ctx_message(ctx), cases[i].want[k]);
        fbs_channel_table_destroy(t);
    }
    fbs_channel_table *t = NULL;
    CHECK_INT_EQ(fbs_channel_table_load(ctx, acq_path("none.csv"), &t), FBS_ERR_NOTFOUND);
    fbs_ctx_destroy(ctx);
}

FBS_TEST(channels_table_must_match_recording)
{
    fbs_ctx *ctx;
    REQUIRE(fbs_ctx_create(&ctx) == FBS_OK);
    const char *p = acq_path("two.csv");
    REQUIRE(acq_write_text(p, "channel,name,role,dof,sensitivity,unit,full_scale_v\n1,h,force,frame:z,2,N,\n"
                              "2,a,response,seat:z,10,g,\n") == 0);
    fbs_channel_table *t = NULL;
    REQUIRE_OK(ctx, fbs_channel_table_load(ctx, p, &t));
    double fr[3 * 100] = {0};
    const char *w = acq_path("three.wav");
    REQUIRE_OK(ctx, acq_write_rec(ctx, w, FBS_REC_WAV_FLOAT, 1000, 3, fr, 100));
    fbs_recording *r = NULL;
    REQUIRE_OK(ctx, fbs_recording_open(ctx, w, NULL, &r));
    CHECK_INT_EQ(fbs_channel_table_check(ctx, t, r), FBS_ERR_DIM);
    CHECK(strstr(fbs_ctx_message(ctx), "3 channels") != NULL);
    CHECK(strstr(fbs_ctx_message(ctx), "two.csv") != NULL);
    fbs_recording_close(r);
    fbs_channel_table_destroy(t);
    fbs_ctx_destroy(ctx);
}
